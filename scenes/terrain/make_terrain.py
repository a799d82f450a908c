"""Writes the bundled terrain files (run from anywhere; needs numpy):

- crater.png: a 16-bit greyscale height map, 81 x 61 samples over 0.4 m (x) by 0.3 m (z), of a
  bowl-shaped crater 0.01 m deep and 0.1 m in radius with a raised rim in a gently undulating
  plain, its steepest slope 18 degrees (the sand's friction angle is 21.9);
  black and white are the heights `heights = [0.02, 0.12]` of scenes/crater_field.toml. Row 0 is
  the smallest z (the top row of the image).
"""
import os, struct, zlib
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
LOW, HIGH = 0.02, 0.12          # heights of black and white, m


def crater(x, z):
    """Ground height over (x, z), m: plain at 0.085 m, a crater centred at (0.2, 0.15)."""
    r = np.hypot(x - 0.2, z - 0.15)
    plain = 0.085 + 0.002 * np.sin(2 * np.pi * x / 0.2) * np.cos(2 * np.pi * z / 0.3)
    bowl = -0.01 * np.clip(1 - (r / 0.1) ** 2, 0, None)
    rim = 0.003 * np.exp(-((r - 0.11) / 0.03) ** 2)
    return plain + bowl + rim


def write_png16(path, levels):
    """A 16-bit greyscale PNG of the integer array `levels` (rows top to bottom)."""
    rows, cols = levels.shape
    raw = b"".join(b"\x00" + levels[r].astype(">u2").tobytes() for r in range(rows))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    header = struct.pack(">IIBBBBB", cols, rows, 16, 0, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9))
                + chunk(b"IEND", b""))


if __name__ == "__main__":
    x, z = np.meshgrid(np.linspace(0.0, 0.4, 81), np.linspace(0.0, 0.3, 61))
    h = crater(x, z)
    assert h.min() > LOW and h.max() < HIGH
    gz, gx = np.gradient(h, 0.3 / 60, 0.4 / 80)
    print("steepest slope %.1f degrees" % np.degrees(np.arctan(np.hypot(gx, gz).max())))
    write_png16(os.path.join(HERE, "crater.png"), np.round((h - LOW) / (HIGH - LOW) * 65535))
    print("crater.png: heights %.4f..%.4f m" % (h.min(), h.max()))
