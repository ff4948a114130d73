"""Saving the paper run's figures: a plain ``savefig`` (matplotlib makes an Agg canvas and
draws each figure twice, the first time with drawing switched off, for the layout engine)
against :func:`tvaopt.plotting.save_figure`'s way (one Agg canvas kept by the figure, the
engine run once at the file's dpi, then one draw). Usage::

    python benchmarks/figure_saving.py [--rounds 5]

Runs ``tvaopt run configs/paper`` once in this process (``--workers 1``) and keeps a pickled
copy of every figure it saves; then, alternately, saves fresh copies of all of them to memory
both ways, and prints the best CPU time of each, the ratio, and whether the pixels are the
same.
"""

from __future__ import annotations

import argparse
import io
import pickle
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import tvaopt.plotting as plotting
import tvaopt.studies.runner as runner

REPO = Path(__file__).resolve().parents[1]
DPI = 150.0


def _png(fig, laid_out: bool) -> bytes:
    buf = io.BytesIO()
    kwargs = {"format": "png", "dpi": DPI,
              "pil_kwargs": {"compress_level": plotting.PNG_COMPRESS_LEVEL}}
    if laid_out:
        plotting._write_png(fig, buf, DPI)
    else:
        fig.savefig(buf, **kwargs)
    return buf.getvalue()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    pickles: list[bytes] = []
    save = plotting.save_figure

    def keep(fig, path, **kwargs):
        pickles.append(pickle.dumps(fig))
        return save(fig, path, **kwargs)

    plotting.save_figure = keep
    with tempfile.TemporaryDirectory() as out:
        runner.run([REPO / "configs" / "paper"], out, quiet=True, workers=1, report=False)
    plotting.save_figure = save
    ways = {"plain savefig": False, "save_figure's way": True}
    best = dict.fromkeys(ways, np.inf)
    pixels: dict[str, list[np.ndarray]] = {}
    for _ in range(args.rounds):
        for name, laid_out in ways.items():
            figs = [pickle.loads(p) for p in pickles]
            t0 = time.process_time()
            files = [_png(f, laid_out) for f in figs]
            best[name] = min(best[name], time.process_time() - t0)
            pixels[name] = [np.asarray(Image.open(io.BytesIO(b))) for b in files]
    print(f"{len(pickles)} figures of the paper run, best of {args.rounds} rounds:")
    for name in ways:
        print(f"  {name:20s} {best[name]:.3f} s CPU")
    a, b = pixels.values()
    same = all(x.shape == y.shape and np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    first, second = best.values()
    print(f"  ratio {first / second:.2f}x; pixels the same: {same}")


if __name__ == "__main__":
    main()
