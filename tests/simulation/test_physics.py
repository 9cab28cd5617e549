"""MuJoCo's warnings during a simulation: collected, never written into the working
directory."""

import pytest

mujoco = pytest.importorskip("mujoco")

from skcontact.simulation.physics import mujoco_warnings  # noqa: E402

UNSTABLE = """<mujoco><option timestep="0.01"/><worldbody><body>
<joint type="hinge" stiffness="1e12"/><geom size="0.1" mass="1e-6"/>
</body></worldbody></mujoco>"""


def _diverge():
    model = mujoco.MjModel.from_xml_string(UNSTABLE)
    data = mujoco.MjData(model)
    data.qpos[0] = 1.0
    mujoco.mj_step(model, data, 50)
    return data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number


def test_a_divergence_is_collected_not_logged_to_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with mujoco_warnings() as messages:
        assert _diverge() > 0
    assert len(messages) >= 1 and "unstable" in messages[0].lower()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_the_previous_handler_is_restored_even_after_an_error():
    outer = []
    mujoco.set_mju_user_warning(outer.append)
    try:
        with pytest.raises(RuntimeError), mujoco_warnings() as inner:
            raise RuntimeError("inside")
        assert mujoco.get_mju_user_warning() is not None
        _diverge()
        assert outer and not inner
    finally:
        mujoco.set_mju_user_warning(None)
