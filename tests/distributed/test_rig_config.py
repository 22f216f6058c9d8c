"""The rig actor's settings: what the emulated MAV is, and the settings that cannot go together."""

from __future__ import annotations

import pytest

from distributed.config import ExperimentConfig
from distributed.rig_actor import rig_task
from distributed.rig_config import RigConfig, local_resources, tilt_envelope_gap


def test_the_emulated_mav_is_the_emulators_world_with_the_given_fields_over_it() -> None:
    rig = RigConfig(
        emulate=True, emulator_mav={"airframe": {"k_bat": 0.8}, "randomisation": {"enabled": False}}
    )
    mav = rig.emulated_mav()
    assert mav.control_hz == 100.0 and mav.airframe.k_bat == 0.8 and not mav.randomisation.enabled
    assert mav.airframe.mass_kg == RigConfig(emulate=True).emulated_mav().airframe.mass_kg  # others kept
    assert RigConfig(emulate=True).emulated_mav().randomisation.enabled  # default: one randomised draw
    assert local_resources(rig) == {"rig": 1.0}


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"emulate": True, "emulator_mav": {"airframe": {"k_bat": -1.0}}}, r"(?s)rig.emulator_mav:.*k_bat"),
        ({"emulate": True, "emulator_mav": {"airframe": {"wings": 3}}}, r"(?s)rig.emulator_mav:.*wings"),
        ({"emulate": True, "emulator_mav": {"control_hz": 5.0}}, r"control_hz is the world rate"),
        ({"emulator_mav": {"airframe": {"k_bat": 0.8}}}, r"needs rig.emulate: true"),
        ({"emulate": True, "time_scale": 0.0}, r"time_scale"),
        ({"emulate": True, "auto_reset": True}, r"rig.auto_reset waits for the MAV to hang still"),
    ],
)
def test_bad_rig_settings_are_refused_naming_the_field(fields: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        RigConfig(**fields)


def test_a_rig_task_that_stacks_frames_is_refused_before_any_flight() -> None:
    fields = {"env": {"id": "tether/MAV-StringClimb-v0", "kwargs": {}}, "rig": {"emulate": True}}
    assert rig_task(ExperimentConfig.model_validate(fields)).env.id == "tether/MAV-StringClimb-v0"
    fields["env"]["kwargs"] = {"frame_stack": 2}
    with pytest.raises(ValueError, match=r"frame_stack=2, but the rig observes one frame"):
        rig_task(ExperimentConfig.model_validate(fields))


@pytest.mark.parametrize(
    ("goal", "warned"), [({}, True), ({"max_tilt_deg": 120.0}, True), ({"max_tilt_deg": 80.0}, False)]
)
def test_a_rig_task_whose_sim_tilts_past_the_rigs_safety_limit_is_named(
    goal: dict, warned: bool, caplog: pytest.LogCaptureFixture
) -> None:
    fields = {"env": {"id": "tether/MAV-StringClimb-v0", "kwargs": {"goal": goal}}, "rig": {"emulate": True}}
    gap = tilt_envelope_gap("climb", fields["env"]["kwargs"])
    assert (gap is not None) == warned
    if warned:
        assert "max_tilt_deg=80" in gap and "climb" in gap
    with caplog.at_level("WARNING", logger="distributed.rig_actor"):
        rig_task(ExperimentConfig.model_validate(fields))
    assert ("the rig's safety layer's 80 deg" in caplog.text) == warned
