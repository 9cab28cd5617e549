"""scikit-learn's own estimator checks on every public estimator.

Each check we cannot pass is listed with the reason; everything else must pass.
"""

import importlib.util

from sklearn.linear_model import LogisticRegression
from sklearn.utils.estimator_checks import parametrize_with_checks

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    LSTMClassifier,
    MajorityVote,
)
from skcontact.classifiers.convolution_based import HydraClassifier
from skcontact.classifiers.feature_based import SummaryFeatures
from skcontact.training import AugmentedClassifier, ChannelScaler, SeedEnsemble

SKORCH_INIT = (
    "skorch's NeuralNet.__init__ sets history_, initialized_ and virtual_params_; the "
    "networks inherit skorch's constructor to keep all of skorch's features"
)
BATCH_ROUNDING = (
    "float32 torch networks: a window's probabilities depend, by about one float32 ulp "
    "(measured <= 1.8e-7, bounded at 1e-5 by test_networks.py::"
    "test_probabilities_do_not_depend_on_batch_companions_beyond_rounding), on which windows "
    "share its batch and where it sits: the BLAS kernels torch calls (and ConvTran's "
    "chunks) sum in an order that depends on the matrix sizes and the CPU's instruction set "
    "(seen with the AVX-512 kernels); the check asks for rtol 1e-7"
)
# scikit-learn's checks feed tabular 2-D data (n_samples, n_features); skcontact reads 2-D
# input as univariate series (n_samples, n_timepoints), the sktime convention. The
# configurations below are sized so that the checks' data holds their windows.
ESTIMATORS = [
    SummaryFeatures(),
    ChannelScaler(),
    HydraClassifier(n_groups=4, random_state=0),
    ContactWindows(length=1, offset_ms=1, onset_index=0, mode="fixed", sampling_rate=1000),
    MajorityVote(),  # fit checks X (read as window probabilities) and learns nothing
    GRUClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=20, lr=0.05,
                  train_split=None, verbose=0, random_state=0),
    LSTMClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=20, lr=0.05,
                   train_split=None, verbose=0, random_state=0),
    ConvTranClassifier(module__emb_size=4, module__dim_ff=16, max_epochs=15, lr=3e-2,
                       batch_size=64, train_split=None, verbose=0, random_state=0),
    ContactClassifier(
        windows=ContactWindows(length=2, offset_ms=2, onset_index=0, mode="fixed",
                               sampling_rate=1000),
        estimator=GRUClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=20,
                                lr=0.05, verbose=0),
        vote=MajorityVote(n_predictions=1),
        validation_fraction=None,
        random_state=0,
    ),
]


if importlib.util.find_spec("sktime") is not None:  # the baselines need the sktime extra
    from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier

    from skcontact.classifiers.convolution_based import MiniRocketClassifier, MultiRocketClassifier
    from skcontact.interop import SktimeClassifier

    ESTIMATORS += [
        SktimeClassifier(KNeighborsTimeSeriesClassifier(distance="euclidean"), random_state=0),
        MiniRocketClassifier(n_kernels=84, random_state=0),
        MiniRocketClassifier(n_kernels=84, head=LogisticRegression(), random_state=0),
        MultiRocketClassifier(n_kernels=84, random_state=0),
        SeedEnsemble(MiniRocketClassifier(n_kernels=84, head=LogisticRegression()),
                     n_members=2, random_state=0),
        AugmentedClassifier(MiniRocketClassifier(n_kernels=84, random_state=0), noise=0.05,
                            onset_index=1, random_state=0),
    ]


def expected_failures(estimator):
    if isinstance(estimator, (GRUClassifier, LSTMClassifier, ConvTranClassifier)):
        return {"check_no_attributes_set_in_init": SKORCH_INIT,
                "check_methods_sample_order_invariance": BATCH_ROUNDING}
    if isinstance(estimator, ContactClassifier):
        return {
            "check_methods_sample_order_invariance": BATCH_ROUNDING,
            "check_fit2d_1feature": (
                "a 1-feature 2-D input is a series of 1 time point, too short for the "
                "2-sample window; the error says so in terms of time points and windows"
            ),
        }
    if isinstance(estimator, HydraClassifier):
        return {
            "check_fit2d_1feature": (
                "a 1-feature 2-D input is a series of 1 time point: no first difference to "
                "convolve; the error says so in terms of time points"
            ),
        }
    if isinstance(estimator, AugmentedClassifier):
        return {
            "check_fit2d_1feature": (
                "a 1-feature 2-D input is a series of 1 time point: no sample before the "
                "onset to scale around; the error says so in terms of time points"
            ),
        }
    return {}


def readable_ids(mark):
    """Short, stable test ids ("GRUClassifier-check_fit2d_1sample") for pytest-xdist."""
    def check_name(check):
        while hasattr(check, "func"):
            check = check.func
        return check.__name__

    ids = []
    for param in mark.args[1]:
        estimator, check = param.values if hasattr(param, "values") else param
        ids.append(f"{type(estimator).__name__}-{check_name(check)}")
    mark.kwargs["ids"] = ids
    return mark


@readable_ids(parametrize_with_checks(ESTIMATORS, expected_failed_checks=expected_failures))
def test_sklearn_compatible(estimator, check):
    check(estimator)
