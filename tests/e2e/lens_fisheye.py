#!/usr/bin/env python3
"""lens_fisheye.py: a fisheye lens as OpenCV's fisheye model has it.

The checkerboard of checkerboard.py is rendered by the real sdgc
through an ideal pinhole and through OpenCV's fisheye model (four
coefficients, the principal point moved off centre). Then, with
OpenCV's own cv2.fisheye:
  - cv2.fisheye.undistortImage of the fisheye image, with the K and the
    coefficients the manifest gives (and the same K for the result),
    finds the board's inner corners where the pinhole image has them,
    within an eighth of a pixel on average (a lens a fifth weaker than
    the manifest says is caught);
  - cv2.fisheye.projectPoints of the board's eight corners, with the
    manifest's camera pose, K and coefficients, gives the projected 3D
    box the manifest reports (box3d, shifted by OpenCV's half-pixel
    convention) within a thousandth of a pixel;
  - the manifest names the model, fisheye, and gives the scene's four
    coefficients; the pinhole run names the pinhole model.

numpy and opencv-python-headless come from PyPI (scripts/setup installs
them); without them the test exits 77 (checkerboard.py), which meson
reports as skipped."""
import sys

from checkerboard import (box_corners_world, expect_box3d, expect_pinhole_corners, opencv_pose,
                          render_with_and_without)

import cv2
import numpy as np

LENS = {"k1": 0.3, "k2": -0.05, "k3": 0.01, "k4": -0.002}


def main():
    pinhole, pinhole_line, fisheye, lens_line = render_with_and_without("fisheye", LENS)

    camera = lens_line["camera"]
    if pinhole_line["camera"]["distortion_model"] != "pinhole":
        sys.exit(f"FAIL: the pinhole reports model {pinhole_line['camera']['distortion_model']}")
    if camera["distortion_model"] != "fisheye":
        sys.exit(f"FAIL: the fisheye reports model {camera['distortion_model']}")
    want = list(LENS.values())
    if not np.allclose(camera["distortion"], want, atol=1e-7):
        sys.exit(f"FAIL: the fisheye reports coefficients {camera['distortion']}, the scene gives {want}")

    K, D = np.array(camera["K"], np.float64), np.array(camera["distortion"], np.float64)
    undistorted = cv2.fisheye.undistortImage(fisheye, K, D, Knew=K)
    expect_pinhole_corners(pinhole, pinhole_line, undistorted, K, "cv2.fisheye.undistortImage")

    rvec, tvec = opencv_pose(camera)
    projected, _ = cv2.fisheye.projectPoints(box_corners_world().reshape(1, -1, 3), rvec, tvec, K, D)
    expect_box3d(lens_line, projected, "cv2.fisheye.projectPoints")
    print("OK")


main()
