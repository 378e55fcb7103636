#!/usr/bin/env python3
# Coverage masks of two renders (binary PPMs, P6): a pixel is covered when any
# channel exceeds 8 of 255. Prints the percentage of pixels whose masks agree,
# then each image's covered percentage.
#   python3 bench/mask_agreement.py A.ppm B.ppm
import sys


def mask(path):
    data = open(path, 'rb').read()
    parts, pos = [], 0
    while len(parts) < 4:  # P6 width height maxval, whitespace separated
        while data[pos:pos + 1].isspace():
            pos += 1
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        parts.append(data[pos:end])
        pos = end
    pos += 1
    w, h = int(parts[1]), int(parts[2])
    px = data[pos:pos + 3 * w * h]
    return [max(px[3 * i:3 * i + 3]) > 8 for i in range(w * h)]


a, b = mask(sys.argv[1]), mask(sys.argv[2])
same = sum(x == y for x, y in zip(a, b))
print(f"{100.0 * same / len(a):.3f} {100.0 * sum(a) / len(a):.1f} {100.0 * sum(b) / len(b):.1f}")
