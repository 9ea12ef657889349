"""Sends a fixed sequence of calls with tev's own Python client (tevclient, from PyPI) to
127.0.0.1:PORT, the reference the Rust encoder's bytes are compared with."""
import sys

import numpy as np
import tevclient


def value(x, y, c):
    # The same formula as the Rust test: exact in f32, negative values and fractions included.
    return ((x * 7 + y * 13 + c * 5) % 17) / 4.0 - 1.0


def main():
    port = int(sys.argv[1])
    w, h = 300, 200
    image = np.fromfunction(lambda y, x, c: value(x, y, c), (h, w, 3), dtype=np.float32)
    single = np.fromfunction(lambda y, x: value(x, y, 9), (5, 3), dtype=np.float32)
    with tevclient.Ipc("127.0.0.1", port) as tev:
        tev.create_image("lumen: test", w, h, ["R", "G", "B", "depth.Y"], grab_focus=True)
        tev.update_image("lumen: test", image, ["R", "G", "B"])
        tev.update_image("lumen: test", single, ["depth.Y"], x=10, y=20, grab_focus=True)
        tev.reload_image("lumen: test", grab_focus=False)
        tev.open_image("/tmp/a b.exr", "diffuse", grab_focus=True)
        tev.close_image("lumen: test")


main()
