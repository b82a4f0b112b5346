"""cgpng - a PNG decoder for the command tests (python3 standard library only:
8-bit grey, grey+alpha, RGB and RGBA, non-interlaced, every filter), so the
tests read cg-render's output without trusting cg's own PNG code.

    import cgpng
    img = cgpng.read(path)      # img.w, img.h, img.ch, img.px (bytes, row-major)
    img.pixel(x, y)             # tuple of ch values
"""
import struct
import zlib


class Image:
    def __init__(self, w, h, ch, px):
        self.w, self.h, self.ch, self.px = w, h, ch, px

    def pixel(self, x, y):
        i = (y * self.w + x) * self.ch
        return tuple(self.px[i:i + self.ch])

    def rgb(self, x, y):
        p = self.pixel(x, y)
        return p[:3] if self.ch >= 3 else (p[0], p[0], p[0])


def read(path):
    d = open(path, 'rb').read()
    if d[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError(path + ': not a PNG')
    p, idat, w = 8, b'', 0
    while p < len(d):
        n, t = struct.unpack('>I4s', d[p:p + 8])
        c = d[p + 8:p + 8 + n]
        p += 12 + n
        if t == b'IHDR':
            w, h, bd, ct, _, _, il = struct.unpack('>IIBBBBB', c[:13])
            if bd != 8 or il != 0:
                raise ValueError(path + ': only 8-bit non-interlaced PNGs')
        elif t == b'IDAT':
            idat += c
        elif t == b'IEND':
            break
    ch = {0: 1, 4: 2, 2: 3, 6: 4}[ct]
    raw = zlib.decompress(idat)
    stride = w * ch
    out = bytearray(stride * h)
    prev = bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(ch, stride):
                line[i] = (line[i] + line[i - ch]) & 255
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif f == 3:
            for i in range(stride):
                a = line[i - ch] if i >= ch else 0
                line[i] = (line[i] + (a + prev[i]) // 2) & 255
        elif f == 4:
            for i in range(stride):
                a = line[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0:
            raise ValueError(path + ': bad filter %d' % f)
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return Image(w, h, ch, bytes(out))


def mask(img, bg=None, tol=12):
    """Pixels that differ from the background (default: the top-left pixel)
    by more than tol in any channel; for RGBA, alpha > 0."""
    if img.ch == 4 and bg is None:
        return [img.px[i * 4 + 3] > 0 for i in range(img.w * img.h)]
    bg = bg or img.rgb(0, 0)
    n = min(img.ch, 3)
    return [any(abs(img.px[i * img.ch + k] - bg[k]) > tol for k in range(n)) for i in range(img.w * img.h)]


def iou(a, b):
    inter = sum(1 for x, y in zip(a, b) if x and y)
    union = sum(1 for x, y in zip(a, b) if x or y)
    return inter / union if union else 1.0
