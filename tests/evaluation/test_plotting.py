"""plot_contacts draws the classes' signals around the onset."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from skcontact.datasets import load_panda_contacts
from skcontact.evaluation.plotting import plot_contacts


def test_plot_contacts_draws_each_class_and_feature(tmp_path):
    contacts = load_panda_contacts("test")
    fig = plot_contacts(contacts, features=("tau_J", "de"))
    assert len(fig.axes) == 4
    top, bottom = fig.axes[0], fig.axes[2]
    assert len(top.lines) == 3 * 7 + 1  # 7 joints per class + the onset line
    legend = [t.get_text() for t in bottom.get_legend().get_texts()]
    assert legend == [f"{c} ({np.sum(contacts.y == c)})" for c in ("aluminium", "human", "pvc")]
    fig.savefig(tmp_path / "signals.png")
    assert (tmp_path / "signals.png").stat().st_size > 10_000


def test_plot_contacts_errors():
    contacts = load_panda_contacts("test")
    with pytest.raises(ValueError, match=r"features \['q'\] are not in"):
        plot_contacts(contacts, features=("q",))
    with pytest.raises(ValueError, match="baseline_ms=-500 lies outside"):
        plot_contacts(contacts, baseline_ms=-500)
    with pytest.raises(ValueError, match="empty"):
        plot_contacts(contacts.subset(np.zeros(len(contacts), dtype=bool)))
