#!/usr/bin/env python3
"""blackbody.py: a lamp's colour temperature as the CIE defines it.

For temperatures from 1000 K to 40 000 K, Planck's law integrated over the
CIE 1931 2-degree standard observer as colour-science (PyPI) tabulates it
at 1 nm, turned to linear sRGB (IEC 61966-2-1), clipped at 0 and scaled to
luminance 1, against what sdgc's color_blackbody_rgb gives (printed by
print_blackbody, argv[1]): within 0.05% of the largest channel. Skips
(77) where colour-science is not installed.
"""
import subprocess
import sys

try:
    import numpy as np
    import colour
except ImportError as error:
    print(f"SKIP: colour-science is not installed ({error}); pip install colour-science")
    sys.exit(77)

C2 = 1.4387769e-2  # h c / k_B, in m K
SRGB = np.array([[3.2404542, -1.5371385, -0.4985314],
                 [-0.9692660, 1.8760108, 0.0415560],
                 [0.0556434, -0.2040259, 1.0572252]])
LUMINANCE = np.array([0.2126729, 0.7151522, 0.0721750])


def planck_rgb(kelvin, cmfs):
    nm = cmfs.wavelengths
    m = nm * 1e-9
    radiance = 1.0 / (m ** 5 * (np.exp(C2 / (m * kelvin)) - 1.0))
    xyz = (radiance[:, None] * cmfs.values).sum(axis=0)
    rgb = np.clip(SRGB @ xyz, 0, None)
    return rgb / (LUMINANCE @ rgb)


def main():
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    kelvins = [1000, 1500, 2000, 2700, 3000, 4000, 5000, 6500, 8000, 10000, 20000, 40000]
    out = subprocess.run([sys.argv[1]] + [str(k) for k in kelvins], check=True,
                         capture_output=True, text=True).stdout.split("\n")
    worst = 0.0
    for kelvin, line in zip(kelvins, out):
        got = np.array([float(v) for v in line.split()[1:]])
        want = planck_rgb(kelvin, cmfs)
        error = np.abs(got - want).max() / want.max()
        worst = max(worst, error)
        print(f"{kelvin:6d} K  sdgc {got.round(6)}  CIE {want.round(6)}  {100 * error:.4f}%")
        assert error <= 5e-4, f"{kelvin} K is {100 * error:.3f}% off the Planck-CIE integral"
    print(f"worst {100 * worst:.4f}% of the largest channel")


if __name__ == "__main__":
    main()
