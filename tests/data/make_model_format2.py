"""Writes tests/data/model_format2.skc and model_format2_expected.npz: a format-2 model
file written before the package tree was reorganised (issue 19), whose class paths name
the modules of that time (``skcontact.modules.ConvTranModule``).
tests/test_persistence.py loads it with the current package and compares the
predictions recorded beside it.

Made with (from the repository root, at commit 07435e9)::

    python tests/data/make_model_format2.py
"""

from pathlib import Path

import numpy as np

import skcontact
from skcontact import ContactClassifier, ContactWindows, ConvTranClassifier, MajorityVote

HERE = Path(__file__).parent


def main():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(12, 3, 100)).astype("float32")
    y = np.tile(["a", "b"], 6)
    net = ConvTranClassifier(module__emb_size=8, module__num_heads=2, module__dim_ff=8,
                             max_epochs=2, verbose=0)
    clf = ContactClassifier(windows=ContactWindows(step=8),
                            vote=MajorityVote(n_predictions=3), estimator=net,
                            random_state=0).fit(X, y)
    skcontact.save(clf, HERE / "model_format2.skc")
    np.savez(HERE / "model_format2_expected.npz", X=X, proba=clf.predict_proba(X),
             latency=clf.decision_latency_ms())


if __name__ == "__main__":
    main()
