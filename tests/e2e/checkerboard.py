"""checkerboard.py: the rendered checkerboard that lens_distortion.py and
lens_fisheye.py hold to OpenCV's own lens models.

A board of 9 x 7 squares, 2 m by 1.6 m, faces a camera 2.2 m away; the
real sdgc renders it through the lens a test gives. This module renders
it and reads back what OpenCV needs: the image, the manifest line, the
board's inner corners, the camera's pose in OpenCV's axes and the
board's box corners in the world. numpy and opencv-python-headless come
from PyPI (scripts/setup installs them); without them importing this
exits 77, which meson reports as the test skipped."""
import json
import os
import subprocess
import sys
import tempfile

SKIP = 77

try:
    import cv2
    import numpy as np
except ImportError as error:
    print(f"SKIP: {error}; `pip install numpy opencv-python-headless` to run this test")
    sys.exit(SKIP)

SDGC = os.environ["SDGC"]
SQUARES = (9, 7)  # the board's squares across and down; inner corners one fewer
SQUARE_PX = 24
BOARD = (2.0, 1.6, 0.02)  # metres: the board's box, its face towards the camera

SCENE = """\
render: {{resolution: [320, 240], subframes: 4, max_bounces: 0}}
classes: {{background: 0, unlabeled: 255, board: 1}}
materials: {{paper: {{diffuse: [1, 1, 1], texture: board.png}}}}
assets: {{board: {{box: [{bx}, {by}, {bz}], class: board}}}}
objects: [{{name: board, asset: board, material: paper, position: [0, 0, 0]}}]
lights: [{{dome: {{radiance: 1}}}}]
camera:
  position: [0, 0, 2.2]
  look_at: [0, 0, 0]
  fov_y: 50
{lens}
"""


def board_texture(path):
    """Black and white squares inside a white margin of one square."""
    cols, rows = SQUARES
    image = np.full(((rows + 2) * SQUARE_PX, (cols + 2) * SQUARE_PX), 255, np.uint8)
    for j in range(rows):
        for i in range(cols):
            if (i + j) % 2 == 0:
                y, x = (j + 1) * SQUARE_PX, (i + 1) * SQUARE_PX
                image[y:y + SQUARE_PX, x:x + SQUARE_PX] = 0
    cv2.imwrite(path, image)


def render(root, name, lens):
    """The board through `lens` (camera keys, indented): its grey image
    and its manifest line."""
    folder = os.path.join(root, name)
    os.makedirs(folder)
    scene = os.path.join(folder, "scene.yaml")
    board_texture(os.path.join(folder, "board.png"))
    with open(scene, "w") as f:
        f.write(SCENE.format(bx=BOARD[0], by=BOARD[1], bz=BOARD[2], lens=lens))
    out = os.path.join(folder, "out")
    subprocess.run([SDGC, scene, "-n", "1", "-j", "2", "-o", out], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "frames.jsonl")) as f:
        manifest = json.loads(f.readline())
    image = cv2.imread(os.path.join(out, manifest["files"]["rgb"]), cv2.IMREAD_GRAYSCALE)
    return image, manifest


def render_with_and_without(model, coefficients):
    """The board through an ideal pinhole and through lens `model`
    (distortion or fisheye) of `coefficients`, its principal point moved
    off centre: each run's grey image and manifest line."""
    lens = (f"  {model}: {{" + ", ".join(f"{k}: {v}" for k, v in coefficients.items()) + "}\n"
            "  principal_point: {dx: 3.5, dy: -2.25}")
    with tempfile.TemporaryDirectory() as root:
        return render(root, "pinhole", "") + render(root, model, lens)


def corners(gray, what):
    pattern = (SQUARES[0] - 1, SQUARES[1] - 1)
    found, points = cv2.findChessboardCorners(gray, pattern)
    if not found:
        sys.exit(f"FAIL: OpenCV finds no {pattern[0]}x{pattern[1]} board in the {what} image")
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    return cv2.cornerSubPix(gray, points, (5, 5), (-1, -1), criteria).reshape(-1, 2)


def expect_pinhole_corners(pinhole, pinhole_line, undistorted, K, how):
    """The undistorted image's inner corners where the pinhole image has
    them: within an eighth of a pixel on average, 0.3 px at most. The
    pinhole's principal point is the centre, the lens's is moved and the
    undistortion (`how`, for the message) keeps it: so compared in
    normalised coordinates, scaled back by fy."""
    K0 = np.array(pinhole_line["camera"]["K"], np.float64)
    a = corners(pinhole, "pinhole")
    b = corners(undistorted, "undistorted")
    a_norm = (a - K0[:2, 2]) / np.diag(K0)[:2]
    b_norm = (b - K[:2, 2]) / np.diag(K)[:2]
    error = np.linalg.norm((a_norm - b_norm) * K[1, 1], axis=1)
    print(f"undistorted corners: mean {error.mean():.3f} px, max {error.max():.3f} px off the pinhole's")
    if error.mean() > 0.12 or error.max() > 0.3:
        sys.exit(f"FAIL: {how} with the manifest's K and coefficients is not the pinhole image")


def opencv_pose(camera):
    """World-to-camera rotation vector and translation, OpenCV's axes
    (x right, y down, z forward) from sdgc's right, up and back."""
    m = np.array(camera["cam_to_world"], dtype=np.float64)
    right, up, back, position = m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3]
    world_from_cv = np.stack([right, -up, -back], axis=1)
    rotation = world_from_cv.T
    rvec, _ = cv2.Rodrigues(rotation)
    return rvec, -rotation @ position


def box_corners_world():
    half = np.array(BOARD) / 2
    return np.array([[half[0] if c & 1 else -half[0], half[1] if c & 2 else -half[1],
                      half[2] if c & 4 else -half[2]] for c in range(8)], dtype=np.float64)


def expect_box3d(line, projected, how):
    """OpenCV's projection (`how`) of the board's box corners is the
    manifest's box3d, shifted by OpenCV's half-pixel convention of pixel
    centres at integers, within a thousandth of a pixel."""
    board = next(i for i in line["instances"] if i["name"] == "board")
    box3d = np.array(board["box3d"], np.float64)[:, :2] - 0.5
    worst = np.abs(projected.reshape(-1, 2) - box3d).max()
    print(f"box3d against {how}: {worst:.5f} px at most")
    if worst > 1e-3:
        sys.exit(f"FAIL: box3d is {worst:.4f} px from {how} of the same corners")
