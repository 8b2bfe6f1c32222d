"""Figure output: matplotlib without a display, PNGs small enough to keep in docs/."""

from pathlib import Path

#: Largest PNG the experiments keep (docs/results holds them).
MAX_PNG_BYTES = 200_000


def save_figure(fig, path: Path, dpi: int = 100) -> Path:
    """Save a matplotlib figure as a PNG under :data:`MAX_PNG_BYTES`, lowering dpi if needed.

    :param fig: the figure (closed afterwards).
    :param path: PNG to write.
    :param dpi: first resolution tried.
    :return: `path`.
    """
    import matplotlib.pyplot as plt
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fig.savefig(path, dpi=dpi)
        if path.stat().st_size <= MAX_PNG_BYTES or dpi <= 50:
            break
        dpi = int(dpi * 0.8)
    plt.close(fig)
    return path


def pyplot():
    """matplotlib.pyplot with the Agg backend (no display needed).

    :return: the pyplot module.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt
