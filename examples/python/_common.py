"""What the figure scripts share: finding vmrheo, the command line, saving a figure."""
import argparse
import os
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parent.parent
PAPER = SOURCE / "examples" / "paper"


def import_vmrheo():
    """vmrheo from PYTHONPATH, else from the build next to the sources (build/python)."""
    try:
        import vmrheo  # noqa: F401
    except ImportError:
        sys.path.insert(0, str(SOURCE / "build" / "python"))
    import matplotlib
    if os.environ.get("MPLBACKEND") is None:
        matplotlib.use("Agg")
    import vmrheo
    return vmrheo


def parser(doc):
    p = argparse.ArgumentParser(description=doc.strip().splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=doc)
    p.add_argument("--scale", choices=("smoke", "reduced"), default="reduced",
                   help="smoke: seconds, only to test the script (its numbers mean nothing); "
                        "reduced (default): the reduced scale of examples/paper/figure.sh")
    p.add_argument("--out", default="paper_py", help="output directory (default paper_py)")
    return p


def save(fig, out, name):
    """OUT/NAME.png and OUT/NAME.svg; returns the PNG's path."""
    os.makedirs(out, exist_ok=True)
    png = os.path.join(out, name + ".png")
    fig.savefig(png, dpi=120, bbox_inches="tight")
    fig.savefig(os.path.join(out, name + ".svg"), bbox_inches="tight")
    return png


class Clock:
    def __init__(self, what):
        self.what, self.t0 = what, time.time()

    def done(self, path):
        print(f"{self.what}: {path} ({time.time() - self.t0:.1f} s)")
