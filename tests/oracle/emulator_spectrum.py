#!/usr/bin/env python3
"""Oracle for test_emulator_spectrum: spectral peaks of a raw emulator record.

usage: emulator_spectrum.py SAMPLES.f32 SAMPLE_RATE_HZ THRESHOLD_M_PER_S2

SAMPLES.f32 holds little-endian float32 frames x, y, z interleaved. Prints one line
"axis frequency_hz amplitude" per local maximum of the single-sided amplitude spectrum
(numpy rfft, rectangular window, amplitude = 2|X|/N) above the threshold.
"""
import sys

import numpy as np


def main() -> int:
    path, fs, threshold = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    x = np.fromfile(path, dtype="<f4").astype(np.float64).reshape(-1, 3)
    n = x.shape[0]
    freqs = np.fft.rfftfreq(n, d=1.0 / fs)
    for axis in range(3):
        amp = 2.0 * np.abs(np.fft.rfft(x[:, axis])) / n
        amp[0] /= 2.0
        inner = (amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:]) & (amp[1:-1] > threshold)
        for i in np.nonzero(inner)[0] + 1:
            print(f"{axis} {freqs[i]:.9f} {amp[i]:.9g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
