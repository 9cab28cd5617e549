"""Test-session settings: one torch thread per test process.

``pytest -n 2`` runs two worker processes on a 2-core machine; each torch op spreading
over both cores as well would oversubscribe them and make small training runs many times
slower.
"""

import pytest
import torch

torch.set_num_threads(1)


@pytest.fixture(autouse=True)
def _torch_threads_unchanged(request):
    """A test that leaves torch's thread count changed fails (and the count is reset), so
    no test's timing or threading assertion depends on which test ran before it."""
    yield
    leaked = torch.get_num_threads()
    if leaked != 1:
        torch.set_num_threads(1)
        pytest.fail(f"{request.node.nodeid} left torch with {leaked} threads (expected 1)")
