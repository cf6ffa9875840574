#!/usr/bin/env python3
"""lens_distortion.py: a distorting lens as OpenCV models it.

A checkerboard is rendered by the real sdgc twice, through an ideal
pinhole and through a lens with OpenCV's five coefficients (barrel
distortion, some tangential, the principal point moved off centre).
Then, with OpenCV itself:
  - cv2.undistort of the distorted image, with the K and the distortion
    the manifest gives, finds the board's inner corners where the pinhole
    image has them, within an eighth of a pixel on average (a lens
    a fifth weaker than the manifest says is caught);
  - cv2.projectPoints of the board's eight corners, with the manifest's
    camera pose, K and distortion, gives the projected 3D box the manifest
    reports (box3d, shifted by OpenCV's half-pixel convention) within a
    thousandth of a pixel: the masks' boxes and the image agree;
  - the pinhole run reports five zero coefficients, the lens run the
    scene's.

numpy and opencv-python-headless come from PyPI (scripts/setup installs
them); without them the test exits 77 (checkerboard.py), which meson
reports as skipped."""
import sys

from checkerboard import (box_corners_world, expect_box3d, expect_pinhole_corners, opencv_pose,
                          render_with_and_without)

import cv2
import numpy as np

LENS = {"k1": -0.18, "k2": 0.03, "p1": 0.002, "p2": -0.0015, "k3": 0.0}


def main():
    pinhole, pinhole_line, distorted, lens_line = render_with_and_without("distortion", LENS)

    if pinhole_line["camera"]["distortion"] != [0.0] * 5:
        sys.exit(f"FAIL: the pinhole reports distortion {pinhole_line['camera']['distortion']}")
    got = lens_line["camera"]["distortion"]
    want = list(LENS.values())
    if not np.allclose(got, want, atol=1e-7):
        sys.exit(f"FAIL: the lens reports distortion {got}, the scene gives {want}")

    camera = lens_line["camera"]
    K, dist = np.array(camera["K"], np.float64), np.array(camera["distortion"], np.float64)
    expect_pinhole_corners(pinhole, pinhole_line, cv2.undistort(distorted, K, dist), K, "cv2.undistort")

    rvec, tvec = opencv_pose(camera)
    projected, _ = cv2.projectPoints(box_corners_world(), rvec, tvec, K, dist)
    expect_box3d(lens_line, projected, "cv2.projectPoints")
    print("OK")


main()
