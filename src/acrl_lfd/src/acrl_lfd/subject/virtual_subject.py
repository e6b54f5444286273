"""A virtual subject performing the thesis's bicep-curl demonstration, as the record phase sees it.

The subject curls the training arm: during elbow flexion the wrist supinates, the hand closes and the
wrist flexes; during extension the wrist pronates, the hand opens and the wrist extends. Each curl varies
in tempo, amplitude and posture. The subject drives the Bento's elbow with biceps/triceps EMG through the
same proportional mapping the arm uses (``bento_teleop.mapping.emg_mapping``): it knows roughly what
effort gives what speed (feedforward) and corrects what it sees (feedback on the elbow angle). The Bento's
wrist and hand mirror the training arm by position control, as in the record phase.

Everything is computed as numpy arrays (:class:`Session`); writing them as a bag is :mod:`acrl_lfd.bags`'s
job. The output depends only on the configuration and the seed.

The sensor gain models another day: electrodes placed a little differently pick up ``gain`` times the
EMG. With ``retune_control`` the experimenter re-tunes the mapping's gains by ``1 / gain`` so that control
feels the same, and only the EMG the learner sees differs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import package_config_path
from acrl_lfd.demonstrations.mapping import DemonstrationMapping, quaternion_roll, roll_quaternion
from acrl_lfd.subject.joint_servo import SimulatedArm
from acrl_lfd.subject.muscles import MuscleControl
from bento_common.validation import ConfigError
from bento_controller.config import load_arm_config
from bento_controller.units import ticks_to_rad
from bento_teleop.mapping.emg_config import load_mapping
from cyberglove.joints import GLOVE_18_JOINT_NAMES

LEARNED_JOINTS = DemonstrationMapping.JOINTS
QUAT_CHANNELS = ("quat_w", "quat_x", "quat_y", "quat_z")
#: One servo encoder tick [rad]: /bento/joint_states positions are whole ticks.
RAD_PER_TICK = float(ticks_to_rad(1) - ticks_to_rad(0))


@dataclass
class Session:
    """One synthesized demonstration: every stream of the record phase as arrays (times in s from 0)."""

    start_time: float
    duration: float
    emg_rate: float
    emg_frame_samples: int
    emg_sensor_ids: list[int]
    emg: np.ndarray  # (samples, sensors) float32 [V]
    aux_rate: float
    aux_frame_samples: int
    aux_sensor_ids: list[int]  # per column
    aux_channel_names: list[str]
    aux: np.ndarray  # (samples, columns) float32 quaternions
    glove_times: np.ndarray
    glove: np.ndarray  # (n, 18) [rad], GLOVE_18_JOINT_NAMES
    target_times: np.ndarray
    targets: np.ndarray  # (n, 3) [rad], LEARNED_JOINTS
    joint_state_times: np.ndarray
    joint_names: list[str]  # the arm's joints, in the order of its configuration
    joint_positions: np.ndarray  # (n, joints) [rad]
    joint_velocities: np.ndarray  # (n, 5) [rad/s]
    truth: dict[str, np.ndarray] = field(default_factory=dict)  # noise-free task signals, for tests

    glove_names = GLOVE_18_JOINT_NAMES
    target_names = LEARNED_JOINTS


def _raised_cosine(u: np.ndarray) -> np.ndarray:
    """0 -> 1 smoothly over u in [0, 1] (clamped)."""
    u = np.clip(u, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * u)


class Schedule:
    """The curls: per trial its start, duration, elbow amplitude and posture values, drawn once."""

    def __init__(
        self, task: Mapping[str, Any], duration: float, lead_in: float, rng: np.random.Generator
    ) -> None:
        tempo = float(task["tempo"])
        period_range = tuple(task["period_range"])
        amplitude_range = tuple(task["amplitude_range"])
        posture_variation = float(task["posture_variation"])
        var = float(task["variability"])
        fractions = [
            float(task[k])
            for k in ("flexion", "top_hold", "extension", "bottom_hold")
        ]
        total = sum(fractions)
        self.fractions = [f / total for f in fractions]
        self.extended = float(task["elbow_extended"])
        amplitude = float(task["amplitude"])
        starts, periods = [], []
        t = float(lead_in)
        while t < duration:
            period = tempo * float(np.clip(1.0 + var * rng.standard_normal(), *period_range))
            starts.append(t)
            periods.append(period)
            t += period
        n = len(starts)
        self.starts = np.array(starts)
        self.periods = np.array(periods)
        self.amplitudes = amplitude * np.clip(1.0 + var * rng.standard_normal(n), *amplitude_range)
        self.postures: dict[str, dict[str, np.ndarray]] = {}
        for joint in LEARNED_JOINTS:
            spec = task["postures"][joint]
            ext, flex = float(spec["extended"]), float(spec["flexed"])
            span = abs(flex - ext)
            jitter = posture_variation * var * span
            self.postures[joint] = {
                # extended value before trial i (index i) and after the last (index n)
                "extended": ext + jitter * rng.standard_normal(n + 1),
                "flexed": flex + jitter * rng.standard_normal(n),
                "delay": np.clip(
                    float(spec["delay"])
                    + posture_variation * var * rng.standard_normal(n),
                    0.0,
                    None,
                ),
                "duration": float(spec["duration"])
                * np.clip(1.0 + var * rng.standard_normal(n), *period_range),
            }

    def _trial(self, t: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.starts) - 1)

    def elbow(self, t: np.ndarray) -> tuple:
        """Intended elbow angle and velocity at times ``t``."""
        t = np.asarray(t, dtype=np.float64)
        i = self._trial(t)
        local = t - self.starts[i]
        period = self.periods[i]
        f_flex, f_top, f_ext, _ = self.fractions
        m_flex, m_ext = f_flex * period, f_ext * period
        ext_start = (f_flex + f_top) * period
        amp = self.amplitudes[i]
        u_flex = local / m_flex
        u_ext = (local - ext_start) / m_ext
        rise = _raised_cosine(u_flex)
        fall = _raised_cosine(u_ext)
        angle = self.extended + amp * (rise - fall)
        moving_flex = (u_flex > 0) & (u_flex < 1)
        moving_ext = (u_ext > 0) & (u_ext < 1)
        velocity = np.where(
            moving_flex, amp * 0.5 * np.pi / m_flex * np.sin(np.pi * np.clip(u_flex, 0, 1)), 0.0
        )
        velocity -= np.where(
            moving_ext, amp * 0.5 * np.pi / m_ext * np.sin(np.pi * np.clip(u_ext, 0, 1)), 0.0
        )
        before = t < self.starts[0]
        angle = np.where(before, self.extended, angle)
        velocity = np.where(before, 0.0, velocity)
        return angle, velocity

    def posture(self, joint: str, t: np.ndarray) -> np.ndarray:
        """Noise-free target angle of a learned joint at times ``t``."""
        t = np.asarray(t, dtype=np.float64)
        i = self._trial(t)
        p = self.postures[joint]
        local = t - self.starts[i]
        period = self.periods[i]
        f_flex, f_top, f_ext, _ = self.fractions
        m_flex, m_ext = f_flex * period, f_ext * period
        ext_start = (f_flex + f_top) * period
        delay, length = p["delay"][i], p["duration"][i]
        to_flexed = _raised_cosine((local - delay * m_flex) / (length * m_flex))
        to_extended = _raised_cosine((local - ext_start - delay * m_ext) / (length * m_ext))
        before, flexed, after = p["extended"][i], p["flexed"][i], p["extended"][i + 1]
        value = before + (flexed - before) * to_flexed
        value = value + (after - flexed) * to_extended
        return np.where(t < self.starts[0], p["extended"][0], value)


def glove_from_posture(
    mapping: DemonstrationMapping,
    hand_model: Mapping[str, Any],
    pitch: np.ndarray,
    hand: np.ndarray,
    noise: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """The 18 glove angles of a hand whose fingers give ``hand`` and whose wrist pitches by ``pitch``.

    ``hand_model`` is the subject configuration's ``glove`` section: how the finger flexion divides
    between the knuckle (MPJ) and middle (PIJ) joints, and the open and closed angles of the other joints.
    """
    names = list(GLOVE_18_JOINT_NAMES)
    n = pitch.shape[0]
    span = mapping.hand_closed - mapping.hand_open
    closure = np.clip((hand - mapping.hand_open) / span, 0.0, 1.0)
    flexion = mapping.flexion_open + (mapping.flexion_closed - mapping.flexion_open) * closure
    glove = np.zeros((n, len(names)))
    # Finger joints share the flexion so that their mean is exactly what the mapping reads.
    fingers = mapping.finger_joints
    shares = np.array(
        [
            float(hand_model["mpj_share"] if name.endswith("MPJ") else hand_model["pij_share"])
            for name in fingers
        ]
    )
    shares = shares / shares.mean()
    for name, share in zip(fingers, shares):
        glove[:, names.index(name)] = share * flexion
    for name, (opened, closed) in hand_model["other_joints"].items():
        if name not in names:
            raise ConfigError([f"glove.other_joints: {name!r} is not a glove joint"])
        glove[:, names.index(name)] = opened + (closed - opened) * closure
    glove[:, names.index(mapping.pitch_joint)] = pitch / mapping.pitch_sign
    glove += noise * rng.standard_normal(glove.shape)
    return glove


def _quantize(values: np.ndarray, resolution: float) -> np.ndarray:
    """``values`` rounded to a sensor's resolution (encoder ticks, glove sensor counts)."""
    return np.round(values / resolution) * resolution


def _sample_times(rate: float, duration: float) -> np.ndarray:
    return np.arange(math.floor(duration * rate)) / rate


class VirtualSubject:
    """Synthesizes :class:`Session` s from a subject configuration (config/subject.yaml)."""

    def __init__(self, config: Mapping[str, Any], lfd_config: Mapping[str, Any]) -> None:
        self.config = config
        self.lfd = lfd_config
        self.mapping = DemonstrationMapping(lfd_config["demonstration"])
        self.elbow_joint = lfd_config["elbow_joint"]
        self.arm = load_arm_config(package_config_path("bento_controller", lfd_config["arm_config"]))
        self.joint_names = list(self.arm.names)
        missing = [j for j in (self.elbow_joint, *LEARNED_JOINTS) if j not in self.joint_names]
        if missing:
            raise ConfigError([f"has no joints {missing}"], lfd_config["arm_config"], "arm configuration")
        self.limits = arm_joint_limits(lfd_config["arm_config"], self.joint_names)
        self.control_path = package_config_path("bento_teleop", lfd_config["proportional_control"])

    def synthesize(self, seed: int | None = None) -> Session:
        cfg = self.config
        session = cfg["session"]
        duration = float(session["duration"])
        seed = int(session["seed"] if seed is None else seed)
        rng = np.random.default_rng(seed)
        schedule = self._schedule(duration, rng)
        sensors = cfg["sensors"]

        # Training-wrist orientation (Trigno AUX, orientation mode) and the glove.
        aux_rate = float(sensors["aux_rate"])
        aux_frame = int(sensors["aux_frame_samples"])
        emg_rate = float(sensors["emg_rate"])
        frame = int(sensors["emg_frame_samples"])
        n_frames = math.floor(duration * emg_rate / frame)
        frame_dt = frame / emg_rate
        n_aux = n_frames * aux_frame
        aux_t = np.arange(n_aux) / aux_rate
        wrist_quat, aux, aux_ids, aux_names = self._orientations(schedule, aux_t, rng)
        glove_t = _sample_times(float(sensors["glove_rate"]), n_frames * frame_dt)
        glove = self._glove(schedule, glove_t, rng)
        # /lfd/targets: the demonstration mapping of each glove sample and the latest wrist roll.
        latest_aux = np.clip(np.searchsorted(aux_t, glove_t, side="right") - 1, 0, n_aux - 1)
        targets = self.mapping.targets(
            glove, quaternion_roll(wrist_quat[latest_aux].astype(np.float32)), GLOVE_18_JOINT_NAMES
        )

        emg, elbow, elbow_vel, distal, distal_vel = self._control_loop(
            schedule, targets, glove_t, n_frames, frame, emg_rate, rng
        )
        frame_end = (np.arange(n_frames) + 1) * frame_dt
        js_t, positions, velocities = self._joint_states(frame_end, n_frames * frame_dt, elbow, elbow_vel,
                                                         distal, distal_vel)
        intended, intended_vel = schedule.elbow(glove_t)
        truth = {
            "time": glove_t,
            "intended_elbow": intended,
            "intended_elbow_velocity": intended_vel,
            "elbow": np.interp(glove_t, frame_end, elbow),
        }
        for joint in LEARNED_JOINTS:
            truth[joint] = schedule.posture(joint, glove_t)
        return Session(
            start_time=float(session["start_time"]),
            duration=n_frames * frame_dt,
            emg_rate=emg_rate,
            emg_frame_samples=frame,
            emg_sensor_ids=list(range(1, int(sensors["emg_sensors"]) + 1)),
            emg=emg,
            aux_rate=aux_rate,
            aux_frame_samples=aux_frame,
            aux_sensor_ids=aux_ids,
            aux_channel_names=aux_names,
            aux=aux,
            glove_times=glove_t,
            glove=glove,
            target_times=glove_t.copy(),
            targets=targets,
            joint_state_times=js_t,
            joint_names=list(self.joint_names),
            joint_positions=positions,
            joint_velocities=velocities,
            truth=truth,
        )

    def _orientations(self, schedule: Schedule, aux_t: np.ndarray, rng: np.random.Generator) -> tuple:
        """The training wrist's quaternion (its roll the wrist rotation's, with noise and wobble) and
        every electrode's orientation channels: (wrist quaternion, AUX samples, sensor ids, channel names)."""
        sensors, noise = self.config["sensors"], self.config["noise"]
        n_aux = aux_t.size
        rot_true = schedule.posture("wrist_rotation", aux_t)
        roll = self.mapping.roll_for(rot_true) + float(noise["roll"]) * rng.standard_normal(n_aux)
        wobble = float(noise["pitch_yaw"])
        wrist_quat = roll_quaternion(
            roll, wobble * rng.standard_normal(n_aux), wobble * rng.standard_normal(n_aux)
        )
        electrodes = [int(s) for s in sensors["electrodes"]]
        imu_sensor = self.mapping.imu_sensor
        if imu_sensor not in electrodes:
            raise ConfigError([f"sensors.electrodes must include the training-wrist IMU sensor {imu_sensor}"])
        aux_columns, aux_ids, aux_names = [], [], []
        for sensor in electrodes:
            if sensor == imu_sensor:
                quat = wrist_quat
            else:  # the upper-arm sensors hold still, each at its own orientation
                sensor_roll = float(sensors["upper_arm_roll"]) * sensor
                quat = roll_quaternion(np.full(n_aux, sensor_roll), np.zeros(n_aux), np.zeros(n_aux))
            aux_columns.append(quat)
            aux_ids.extend([sensor] * 4)
            aux_names.extend(QUAT_CHANNELS)
        return wrist_quat, np.concatenate(aux_columns, axis=1).astype(np.float32), aux_ids, aux_names

    def _glove(self, schedule: Schedule, glove_t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The glove's 18 joints at ``glove_t``: the wrist flexion and hand postures, noisy and quantized."""
        pitch_true = schedule.posture("wrist_flexion", glove_t)
        hand_true = schedule.posture("hand", glove_t)
        noise = float(self.config["noise"]["glove"])
        glove = glove_from_posture(self.mapping, self.config["glove"], pitch_true, hand_true, noise, rng)
        return _quantize(glove, float(self.config["sensors"]["glove_resolution"]))

    def _joint_states(self, frame_end: np.ndarray, duration: float, elbow: np.ndarray,
                      elbow_vel: np.ndarray, distal: np.ndarray, distal_vel: np.ndarray) -> tuple:
        """The arm's joint states (times, positions, velocities) at the joint-state rate, as the driver
        reports them: the latest EMG frame's, quantized to the servos' resolution."""
        sensors = self.config["sensors"]
        js_t = _sample_times(float(sensors["joint_state_rate"]), duration)
        n_frames = frame_end.size
        idx = np.clip(np.searchsorted(frame_end, js_t, side="right") - 1, 0, n_frames - 1)
        positions = np.zeros((js_t.size, len(self.joint_names)))
        velocities = np.zeros_like(positions)
        for column, name in enumerate(self.joint_names):  # joints the session does not move rest at 0
            positions[:, column] = float(np.clip(0.0, *self.limits[name]))
        elbow_column = self.joint_names.index(self.elbow_joint)
        positions[:, elbow_column], velocities[:, elbow_column] = elbow[idx], elbow_vel[idx]
        learned = [self.joint_names.index(name) for name in LEARNED_JOINTS]
        positions[:, learned], velocities[:, learned] = distal[idx], distal_vel[idx]
        positions = _quantize(positions, RAD_PER_TICK)
        velocities = _quantize(velocities, float(sensors["joint_velocity_resolution"]))
        return js_t, positions, velocities

    def _schedule(self, duration: float, rng: np.random.Generator) -> Schedule:
        """The session's trials; a task whose trials differ (acrl_lfd.subject.object_task) overrides this."""
        return Schedule(self.config["task"], duration, float(self.config["session"]["lead_in"]), rng)

    def _control_loop(
        self,
        schedule: Schedule,
        targets: np.ndarray,
        target_t: np.ndarray,
        n_frames: int,
        frame: int,
        emg_rate: float,
        rng: np.random.Generator,
    ) -> tuple:
        """Frame by frame: the subject's EMG, the proportional mapping, the elbow and mirroring servos."""
        cfg, sensors = self.config, self.config["sensors"]
        gain = float(sensors["gain"])
        lsb = float(sensors["emg_lsb"])
        baseline = float(cfg["noise"]["emg_baseline"])

        nominal = load_mapping(self.control_path)
        arm_mapping = load_mapping(self.control_path)
        if sensors["retune_control"]:
            for k, channel in enumerate(arm_mapping.channels):
                arm_mapping.set_channel(k, gain=channel.gain / gain)
        muscles = MuscleControl(nominal, self.elbow_joint, cfg["subject_control"], self.control_path)
        channels = nominal.channels
        sensor_ids = list(range(1, int(sensors["emg_sensors"]) + 1))
        columns = [sensor_ids.index(c.sensor) for c in channels]
        electrodes = [sensor_ids.index(int(s)) for s in sensors["electrodes"]]

        start_angle = float(schedule.elbow(np.zeros(1))[0][0])
        elbow_name = self.elbow_joint
        start = {name: float(targets[0, k]) for k, name in enumerate(LEARNED_JOINTS)}
        start[elbow_name] = start_angle
        arm = SimulatedArm(self.arm, [elbow_name, *LEARNED_JOINTS], start)

        dt = frame / emg_rate
        n_sensors = len(sensor_ids)
        emg = np.zeros((n_frames * frame, n_sensors), dtype=np.float32)
        muscle_noise = rng.standard_normal((n_frames * frame, len(channels)))
        electrode_noise = baseline * rng.standard_normal((n_frames * frame, len(electrodes)))
        elbow_out = np.empty(n_frames)
        elbow_vel = np.empty(n_frames)
        distal_out = np.empty((n_frames, len(LEARNED_JOINTS)))
        distal_vel = np.empty_like(distal_out)
        command_period = 1.0 / arm_mapping.rate
        next_command = 0.0
        mid = (np.arange(n_frames) + 0.5) * dt
        intent, intent_vel = schedule.elbow(mid)
        target_index = np.clip(np.searchsorted(target_t, mid, side="right") - 1, 0, len(target_t) - 1)
        row = np.zeros((frame, n_sensors))
        for k in range(n_frames):
            std = muscles.std(muscles.drive(intent[k], intent_vel[k], arm.position(elbow_name)))
            rows = slice(k * frame, (k + 1) * frame)
            row[:] = 0.0
            row[:, columns] = gain * std * muscle_noise[rows]
            row[:, electrodes] += electrode_noise[rows]
            quantized = np.round(row / lsb) * lsb
            emg[rows] = quantized
            arm_mapping.update(quantized[:, columns])
            now, t_end = k * dt, (k + 1) * dt
            if t_end >= next_command:  # bento_trigno publishes its VELOCITY command at its rate
                command = float(arm_mapping.joint_velocities()[1][arm_mapping.joint_names.index(elbow_name)])
                arm.command({elbow_name: command}, {}, now)
                next_command += command_period
            # the record phase mirrors the training arm on the Bento's wrist and hand by POSITION commands
            arm.command({}, {name: targets[target_index[k], j] for j, name in enumerate(LEARNED_JOINTS)}, now)
            arm.advance(now, dt)
            elbow_out[k], elbow_vel[k] = arm.position(elbow_name), arm.velocity(elbow_name)
            for j, name in enumerate(LEARNED_JOINTS):
                distal_out[k, j], distal_vel[k, j] = arm.position(name), arm.velocity(name)
        return emg, elbow_out, elbow_vel, distal_out, distal_vel
