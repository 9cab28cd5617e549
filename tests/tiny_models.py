"""Tiny models the tests share: a fit takes a fraction of a second on synthetic contacts."""

from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote


def tiny_gru(**params):
    """A one-layer GRU of 8 units, 8 epochs, silent (any parameter overridable)."""
    settings = {"module__hidden_size": 8, "module__num_layers": 1, "max_epochs": 8,
                "verbose": 0}
    settings.update(params)
    return GRUClassifier(**settings)


def sliding_pipeline(**params):
    """Sliding windows (Δoffset 15 ms, Δstep 4), :func:`tiny_gru`, hard vote over 5."""
    settings = {
        "windows": ContactWindows(offset_ms=15, step=4),
        "estimator": tiny_gru(),
        "vote": MajorityVote(n_predictions=5),
        "random_state": 0,
    }
    settings.update(params)
    return ContactClassifier(**settings)


def fixed_pipeline(max_epochs=2, **params):
    """Fixed windows (one per contact, Δoffset 50 ms), a 4-unit GRU without early stopping,
    hard vote over 4: the cheapest pipeline, for tuning and storage tests."""
    return ContactClassifier(
        windows=ContactWindows(mode="fixed", offset_ms=50),
        estimator=tiny_gru(module__hidden_size=4, max_epochs=max_epochs, patience=None),
        vote=MajorityVote(n_predictions=4),
        **params,
    )
