"""Test-session settings: one torch thread per test process.

``pytest -n 2`` runs two worker processes on a 2-core machine; each torch op spreading
over both cores as well would oversubscribe them and make small training runs many times
slower.
"""

import torch

torch.set_num_threads(1)
