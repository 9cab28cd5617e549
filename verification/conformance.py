"""Run scikit-learn's and sktime's own estimator checks on every public estimator.

* scikit-learn: ``sklearn.utils.estimator_checks.check_estimator`` (the checks behind
  ``parametrize_with_checks``) on the configurations of ``tests/test_sklearn_compat.py``
  — the windows, the vote, each network, ``ContactClassifier`` and the baseline adapters —
  with the expected failures listed there (each with its reason);
* sktime: ``sktime.utils.estimator_checks.check_estimator`` on ``AsSktimeClassifier`` with
  each of its ``get_test_params`` configurations (a ContactClassifier around a GRU, one
  around sktime's KNN through ``SktimeClassifier``, a bare LSTM, a bare MiniRocket), with
  the exclusions of ``tests/interop/test_to_sktime.py``.

Writes the pass / skip / expected-failure / failure counts per estimator to
``verification/results/conformance.md``. Slow (several minutes); not part of the tests.

Run::

    python verification/conformance.py
    python verification/conformance.py --only sklearn --no-save
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import sys
import time
import warnings
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "verification" / "results" / "conformance.md"


def _load_test_module(name: str):
    sys.path.insert(0, str(ROOT / "tests"))
    spec = importlib.util.spec_from_file_location(f"skcontact_{name}", ROOT / "tests" /
                                                  f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def describe(estimator) -> str:
    """A short name: the class, plus the wrapped estimator or the head where it matters."""
    name = type(estimator).__name__
    inner = getattr(estimator, "estimator", None)
    if name == "AsSktimeClassifier" and inner is not None:
        wrapped = type(inner).__name__
        if wrapped == "ContactClassifier":
            wrapped += f"({type(inner.estimator).__name__}"
            if type(inner.estimator).__name__ == "SktimeClassifier":
                wrapped += f"({type(inner.estimator.estimator).__name__})"
            wrapped += ")"
        return f"{name}({wrapped})"
    if name == "SktimeClassifier" and inner is not None:
        return f"{name}({type(inner).__name__})"
    if name == "MiniRocketClassifier" and getattr(estimator, "head", None) is not None:
        return f"{name}(head={type(estimator.head).__name__})"
    return name


def run_sklearn():
    """[(estimator name, Counter of statuses, {check: reason} for non-passing checks)]."""
    from sklearn.utils.estimator_checks import check_estimator

    compat = _load_test_module("test_sklearn_compat")
    rows = []
    for estimator in compat.ESTIMATORS:
        expected = compat.expected_failures(estimator)
        started = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            results = check_estimator(estimator, on_fail=None,
                                      expected_failed_checks=expected)
        counts = Counter(r["status"] for r in results)
        reasons = {}
        for r in results:
            if r["status"] == "passed":
                continue
            reason = r["expected_to_fail_reason"] if r["status"] == "xfail" else (
                str(r["exception"]).strip().splitlines()[0] if r["exception"] else "")
            reasons[r["check_name"]] = (r["status"], reason)
        rows.append((describe(estimator), counts, reasons, time.perf_counter() - started))
        print(f"  sklearn {describe(estimator)}: {dict(counts)}", flush=True)
    return rows


def run_sktime():
    """Rows as :func:`run_sklearn` for AsSktimeClassifier's test configurations."""
    from skorch import NeuralNet
    from sktime.utils.estimator_checks import check_estimator

    from skcontact.interop import AsSktimeClassifier

    interop = _load_test_module("test_interop")
    excluded_reason = (
        "skorch's get_params(deep=True) builds its default callbacks afresh on every call, "
        "so sktime's test_set_params sees callbacks__print_log objects that differ by "
        "identity (set_params itself works; scikit-learn's own checks compare shallow "
        "params only)"
    )
    rows = []
    for params in AsSktimeClassifier.get_test_params():
        estimator = AsSktimeClassifier(**params)
        has_skorch = any(isinstance(value, NeuralNet)
                         for value in estimator.get_params(deep=True).values())
        exclude = [interop.SKORCH_CALLBACKS] if has_skorch else []
        started = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # raise_exceptions=False (the default): a failing test's value is its exception
            results = check_estimator(estimator, tests_to_exclude=exclude, verbose=False)
        counts, reasons = Counter(), {}
        for name, result in results.items():
            if result == "PASSED":
                counts["passed"] += 1
            elif isinstance(result, str) and result.startswith("SKIPPED"):
                counts["skipped"] += 1
                reasons[name] = ("skipped", result)
            else:
                counts["failed"] += 1
                reasons[name] = ("failed", str(result).splitlines()[0][:200])
        for test in exclude:
            counts["excluded"] += 1
            reasons[test] = ("excluded", excluded_reason)
        rows.append((describe(estimator), counts, reasons, time.perf_counter() - started))
        print(f"  sktime {describe(estimator)}: {dict(counts)}", flush=True)
    return rows


def table(rows, columns) -> list[str]:
    lines = ["| estimator | " + " | ".join(columns) + " | seconds |",
             "|---|" + "---:|" * (len(columns) + 1)]
    for name, counts, _, seconds in rows:
        lines.append(f"| {name} | " + " | ".join(str(counts.get(c, 0)) for c in columns)
                     + f" | {seconds:.0f} |")
    return lines


def reasons_section(rows) -> list[str]:
    lines = []
    for name, _, reasons, _ in rows:
        for check, (status, reason) in sorted(reasons.items()):
            text = " ".join(str(reason).split()).replace("|", "\\|")
            lines.append(f"- **{name}** `{check}` — {status}: {text}")
    return lines or ["- none"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--only", choices=("sklearn", "sktime"))
    parser.add_argument("--no-save", action="store_true")
    args = parser.parse_args(argv)

    import sklearn
    import torch

    torch.set_num_threads(1)
    started = time.perf_counter()
    sk_rows = [] if args.only == "sktime" else run_sklearn()
    st_rows = [] if args.only == "sklearn" else run_sktime()
    failed = sum(c.get("failed", 0) for _, c, _, _ in sk_rows + st_rows)
    versions = f"scikit-learn {sklearn.__version__}"
    if st_rows:
        import sktime

        versions += f", sktime {sktime.__version__}"
    lines = [
        "# Conformance: scikit-learn's and sktime's estimator checks",
        "",
        f"`python verification/conformance.py` with {versions}, skorch, torch "
        f"{torch.__version__}, on {platform.platform()}, Python {platform.python_version()}, "
        f"{os.cpu_count()} CPUs; {time.perf_counter() - started:.0f} s.",
        "",
        "Configurations: those of `tests/test_sklearn_compat.py` (scikit-learn) and "
        "`AsSktimeClassifier.get_test_params()` (sktime), small networks sized for the "
        "checks' data. skcontact reads 2-D input as univariate series (sktime's numpy2D "
        "convention), so scikit-learn's tabular checks run on series of `n_features` time "
        "points.",
        "",
    ]
    if sk_rows:
        lines += ["## scikit-learn `check_estimator`", "",
                  *table(sk_rows, ("passed", "skipped", "xfail", "failed")), "",
                  "Skipped and expected failures (`xfail`), with their reasons:", "",
                  *reasons_section(sk_rows), ""]
    if st_rows:
        lines += ["## sktime `check_estimator` on `AsSktimeClassifier`", "",
                  *table(st_rows, ("passed", "skipped", "excluded", "failed")), "",
                  "Excluded tests, skips and failures, with their reasons:", "",
                  *reasons_section(st_rows), ""]
    lines += [f"Failed: {failed}.", ""]
    text = "\n".join(lines)
    print(text)
    if not args.no_save:
        RESULTS.write_text(text)
        print(f"wrote {RESULTS}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
