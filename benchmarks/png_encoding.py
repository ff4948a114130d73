"""PNG encoding of the paper run's figures at zlib level 6 (PIL's default) and at
:data:`tvaopt.plotting.PNG_COMPRESS_LEVEL`. Usage::

    python benchmarks/png_encoding.py [--rounds 5]

Runs ``tvaopt run configs/paper`` once in this process (``--workers 1``), keeps the figures'
rendered pixels, then encodes all of them at both levels alternately and prints the best CPU
time of each and the files' total size.
"""

from __future__ import annotations

import argparse
import io
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import tvaopt.plotting as plotting
import tvaopt.studies.runner as runner

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    pixels: list[np.ndarray] = []
    save = plotting.save_figure

    def keep(fig, path, **kwargs):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=kwargs.get("dpi", 150.0))
        pixels.append(np.asarray(Image.open(buf)))
        return save(fig, path, **kwargs)

    plotting.save_figure = keep
    with tempfile.TemporaryDirectory() as out:
        runner.run([REPO / "configs" / "paper"], out, quiet=True, workers=1, report=False)
    levels = (6, plotting.PNG_COMPRESS_LEVEL)
    best = dict.fromkeys(levels, np.inf)
    size = dict.fromkeys(levels, 0)
    for _ in range(args.rounds):
        for level in levels:
            t0, size[level] = time.process_time(), 0
            for a in pixels:
                buf = io.BytesIO()
                Image.fromarray(a).save(buf, format="png", compress_level=level)
                size[level] += buf.tell()
            best[level] = min(best[level], time.process_time() - t0)
    shape = pixels[0].shape
    print(f"{len(pixels)} figures ({shape[1]} x {shape[0]} px and others), best of "
          f"{args.rounds}:")
    for level in levels:
        print(f"  zlib level {level}: {best[level]:.3f} s CPU, {size[level] / 2**20:.2f} MiB")
    print(f"  ratio {best[6] / best[levels[1]]:.2f}x")


if __name__ == "__main__":
    main()
