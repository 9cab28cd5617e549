"""What to fit: the paper's pipelines and the recommended classifier per decision-time budget.

* :mod:`~skcontact.presets.paper` — the paper's best pipelines, its preprocessing grid and
  its constants;
* :mod:`~skcontact.presets.recommend` — :func:`decide_at`, :func:`window_classifier`,
  :func:`with_option` and the recommended classifier per budget;
* :mod:`~skcontact.presets.choose` — choosing the recommendations on any contacts, the
  :class:`Recommendations` table and its JSON file.
"""

from .choose import *  # noqa: F403
from .choose import __all__ as _choose_all
from .paper import *  # noqa: F403
from .paper import __all__ as _paper_all
from .recommend import *  # noqa: F403
from .recommend import __all__ as _recommend_all

__all__ = sorted({*_paper_all, *_recommend_all, *_choose_all})
