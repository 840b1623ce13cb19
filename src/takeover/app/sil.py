"""``takeover sil``: software in the loop, in real time, over a virtual CAN bus.

One process, one ``virtual`` channel, three threads that share one clock:

* the vehicle node (this module): the trial's :class:`~takeover.sim.loop.ClosedLoop`
  behind frames. At ``t0 + kT`` it sends step ``k``'s inputs; at ``t0 + (k+1)T``
  it takes the newest commands and moves the plant over ``[t_k, t_k+1]``
  (command ``k`` acts from ``t_k`` plus the motors' latency, as in ``simulate``:
  with the default 10 ms, the runtime's deadline ``t_k + T/2``). A plant step
  without a fresh command counts in ``late_commands``; the last command is
  held for :data:`HOLD_PERIODS`, then the torques are 0 N m.
* the runtime (:class:`~takeover.runtime.loop.Runtime`, the main thread):
  deadlines ``t0 + kT + T/2``.
* the log writer.

The nodes exchange only frames. ``sil`` takes ``simulate``'s arguments and
resolves them with :func:`~takeover.app.simulate.resolve_trial`, so both run
the same trial.
"""

from __future__ import annotations

import json
import math
import threading
import uuid
from dataclasses import dataclass
from pathlib import Path

import can
import numpy as np

from takeover.control.types import Command, Measurement
from takeover.errors import ConfigError
from takeover.io.files import atomic_write_json, check_out_dir_kind, json_safe, prepare_out_dir
from takeover.runtime.dbc import INPUT_MESSAGES, OUTPUT_MESSAGES, codecs, preview_index
from takeover.runtime.faults import FaultBits
from takeover.runtime.inject import Injector, check_within_run, parse_inject
from takeover.runtime.realtime import monotonic, set_fifo, sleep_until
from takeover.runtime.rx import RxChecker
from takeover.sim.loop import ClosedLoop
from takeover.sim.trace import EXTRA_COLUMNS, TRACE_COLUMNS

__all__ = ["BusCommand", "VehicleNode", "run_sil", "HOLD_PERIODS", "SIM_SCHEMA", "INTERRUPTED"]

#: What an interrupted ``sil`` says, wherever the interrupt lands (in the loop or around it).
INTERRUPTED = ("error: interrupted; no trace.parquet or metrics.json written (log.mcap and timing.json keep the "
               "cycles that ran, if any)")

#: Plant steps a command is held when no fresh one arrived; then 0 N m.
HOLD_PERIODS = 5
_START_DELAY_S = 0.2  # threads started and settled before the first deadline


def _sim_schema() -> dict:
    """The ``/sim`` record: ``row`` and every trace column, typed by the column's dtype."""
    from takeover.runtime.schemas import object_schema
    from takeover.sim.trace import Trace

    types = {"b": {"type": "boolean"}, "i": {"type": "integer"}, "O": {"type": "string"}}
    cols = Trace(1).columns
    props = {"row": {"type": "integer"}} | {
        c: types.get(cols[c].dtype.kind, {"type": ["number", "null"]}) for c in TRACE_COLUMNS + EXTRA_COLUMNS}
    return object_schema("takeover.SimRow", props, "the vehicle node's trace row (takeover.sim.trace columns); "
                         "null: NaN") | {"additionalProperties": False}


#: JSON schema of the ``/sim`` channel.
SIM_SCHEMA = _sim_schema()


@dataclass(slots=True)
class BusCommand(Command):
    """A command as the vehicle received it; ``fault`` from the FAULTS frame's fault bits."""

    bus_fault: bool = False

    @property
    def fault(self) -> bool:
        return self.bus_fault


class VehicleNode:
    """The vehicle side of a trial on a CAN bus.

    Parameters
    ----------
    loop : the trial's plant, road, sensors and driver.
    bus : the vehicle's end of the bus.
    faults : ``--inject`` faults for its transmit path.
    log : records the trace rows (topic ``/sim``).
    rt_priority : run its thread under SCHED_FIFO at this priority (None: the default policy).
    """

    def __init__(self, loop: ClosedLoop, bus: can.BusABC, faults=(), log=None, rt_priority: int | None = None):
        self.loop, self.bus, self.log, self.rt_priority = loop, bus, log, rt_priority
        self.T = loop.dt
        cs = codecs()
        self.injector = Injector(tuple(faults), self.T, cs)
        self._plan = []  # per input message: codec, and how to read each signal from a Measurement
        for name in INPUT_MESSAGES:
            c = cs[name]
            self._plan.append((c, tuple((preview_index(s), s) for s in c.names)))
        self._ctr = dict.fromkeys(INPUT_MESSAGES, 0)
        self.rx = RxChecker([cs[n] for n in OUTPUT_MESSAGES])
        self._h, self._c, self._s, self._f, self._m = (self.rx.messages[n] for n in OUTPUT_MESSAGES)
        self._status_names = cs["STATUS"].names
        self.bits = FaultBits()
        self.late_commands = 0
        self._late_run = 0
        self._cmd = BusCommand(t_s=0.0)
        self.last_row = -1  # the newest trace row recorded (the live status reads it)
        self.stop = False
        self.error: BaseException | None = None

    # ----------------------------------------------------------------- tx
    def send_inputs(self, k: int, m: Measurement) -> None:
        kappa = np.asarray(m.curvature_1_m, dtype=float).ravel()
        for codec, signals in self._plan:
            vals = [float(kappa[j]) if j is not None else float(getattr(m, s)) for j, s in signals]
            ctr = self._ctr[codec.name]
            self._ctr[codec.name] = (ctr + 1) & 0x0F
            if not all(math.isfinite(x) for x in vals):  # a sensor without a value sends nothing (lane_loss)
                continue
            data = self.injector.frame(codec.name, k, codec.pack(vals, ctr))
            if data is not None:
                self.bus.send(can.Message(arbitration_id=codec.frame_id, data=data, is_extended_id=False))

    # ----------------------------------------------------------------- rx
    def take_command(self, j: int) -> BusCommand:
        """The command to apply over the coming plant step (newest accepted frames)."""
        rx = self.rx
        rx.begin(j)
        while (frame := self.bus.recv(0.0)) is not None:
            rx.feed(frame)
        fresh = self._h.last_accepted == j and self._c.last_accepted == j
        if fresh:
            self._late_run = 0
            self._cmd = self._decode((j - 1) * self.T)
            return self._cmd
        self.late_commands += 1
        self._late_run += 1
        cmd = self._cmd
        if self._late_run > HOLD_PERIODS:
            cmd = BusCommand(t_s=cmd.t_s, torque_ref_Nm=cmd.torque_ref_Nm, alpha=cmd.alpha, alpha_ref=cmd.alpha_ref,
                             phase=cmd.phase, ability=cmd.ability, stiffness_est_Nm_rad=cmd.stiffness_est_Nm_rad,
                             takeover_complete=cmd.takeover_complete, status=cmd.status,
                             accel_request_m_s2=cmd.accel_request_m_s2, hazard_request=cmd.hazard_request,
                             bus_fault=cmd.bus_fault)  # the torques go to 0, the brakes stay as requested
        return cmd

    def _decode(self, t_s: float) -> BusCommand:
        h, c = self._h.values, self._c.values
        s = dict(zip(self._status_names, self._s.values)) if self._s.last_accepted >= 0 else {}
        mask = sum(int(v == 1.0) << i for i, v in enumerate(self._f.values)) if self._f.last_accepted >= 0 else 0
        mrm = self._m.values if self._m.last_accepted >= 0 else (0.0, 0.0)
        accel = mrm[0] if math.isfinite(mrm[0]) else 0.0
        return BusCommand(
            t_s=t_s, torque_haptic_Nm=h[0] if h[1] == 1.0 else 0.0, torque_automation_Nm=c[0] if c[1] == 1.0 else 0.0,
            torque_ref_Nm=s.get("torque_ref_Nm", 0.0), alpha=s.get("alpha", 0.0), alpha_ref=s.get("alpha_ref", 0.0),
            phase=int(s.get("phase", 0)), ability=int(round(s.get("ability", -1))),
            stiffness_est_Nm_rad=s.get("stiffness_est_Nm_rad", 0.0),
            takeover_complete=s.get("takeover_complete", 0.0) == 1.0, status=self.bits.codes(mask),
            accel_request_m_s2=accel, hazard_request=mrm[1] == 1.0, bus_fault=self.bits.any_fault(mask))

    # --------------------------------------------------------------- loop
    def step(self, j: int) -> None:
        """The work at ``t0 + jT``: plant step ``j-1`` (if any), then step ``j``'s inputs (if any)."""
        loop = self.loop
        if j > 0:
            k = j - 1
            cmd = self.take_command(j)
            loop.record(k, cmd)
            self.last_row = k
            if self.log is not None:
                self.log.put("/sim", self.row(k))
            if k < loop.n - 1:
                loop.advance(k, cmd)
        if j < loop.n:
            self.send_inputs(j, loop.measurement(j))

    def row(self, k: int) -> dict:
        cols = self.loop.trace.columns
        rec = {"row": k}
        for c in TRACE_COLUMNS + EXTRA_COLUMNS:
            rec[c] = cols[c][k].item() if hasattr(cols[c][k], "item") else cols[c][k]
        return rec

    def run(self, t0: float) -> None:
        """Every step on the clock; an exception is kept in ``error``."""
        try:
            set_fifo(self.rt_priority, lambda m: None)  # the runtime warns once if it is not permitted
            for j in range(self.loop.n + 1):
                if self.stop:
                    break
                sleep_until(t0 + j * self.T)
                self.step(j)
        except BaseException as e:  # noqa: BLE001 - reported by run_sil
            self.error = e


_PHASES = {0: "none", 1: "guidance", 2: "assistance"}


def status_line(node: VehicleNode) -> str | None:
    """The live status of a running trial: time, phase, alpha (None before the first row)."""
    k = node.last_row
    if k < 0:
        return None
    c = node.loop.trace.columns
    done = "complete" if c["takeover_complete"][k] else ("TOR" if c["tor_active"][k] else "automation")
    return (f"t {c['t_s'][k]:6.2f} s / {(node.loop.n - 1) * node.T:.0f} s  {done:<10}  phase "
            f"{_PHASES.get(int(c['phase'][k]), '?'):<10}  alpha {c['alpha'][k]:.2f}")


def _show_status(node: VehicleNode, done: threading.Event, write, every_s: float = 0.25) -> None:
    """Rewrite the status line in place every ``every_s`` until ``done``; then clear it."""
    width = 0
    while not done.wait(every_s):
        line = status_line(node)
        if line is not None:
            width = max(width, len(line))
            write("\r" + line.ljust(width))
    if width:
        write("\r" + " " * width + "\r")


def run_sil(task: str, strategy: str, out: Path, seed: int | None = None, duration: float | None = None,
            config: Path | None = None, participant: int | None = None, study_seed: int | None = None,
            population_seed: int | None = None, inject: str | None = None,
            rt_priority: int | None = None, warn=None, status=None, study: Path | None = None) -> tuple[int, str]:
    """Validate everything, run the trial in real time, write the outputs; (exit code, metrics JSON line).

    ``warn`` gets the warnings (a run that ends before the TOR); ``status``, if given, a live
    status line (``\r`` + time, phase, alpha) four times a second (for a terminal)."""
    from takeover.app.log2parquet import trace_from_records
    from takeover.app.run import load_config
    from takeover.app.simulate import resolve_trial, tor_warning, trial_summary
    from takeover.runtime.log_writer import LogWriter, MemoryLog, TeeLog
    from takeover.runtime.loop import Runtime
    from takeover.runtime.schemas import RUNTIME_SCHEMAS
    from takeover.sim.simulator import make_controller

    faults = parse_inject(inject)
    sim_cfg, params = load_config(config, "with --study the simulation settings are the study's" if study else None)
    ts = resolve_trial(task, strategy, None if study is not None else sim_cfg, duration, seed, participant, study_seed,
                       population_seed, study=study)
    ctrl = make_controller(ts.scenario, ts.strategy, ts.config)
    loop = ClosedLoop(ts.scenario, ctrl.preview_times_s, ts.driver, ts.seed, ts.config, ts.duration_s,
                      {"strategy": ts.strategy})
    T = loop.dt
    check_within_run(faults, T, loop.n)
    check_out_dir_kind(out, "sil")
    channel = f"takeover-sil-{uuid.uuid4().hex}"
    bus_rt, bus_veh = can.Bus(interface="virtual", channel=channel), can.Bus(interface="virtual", channel=channel)
    try:
        try:
            rt = Runtime(ctrl, bus_rt, params, cycles=loop.n, deadline_offset_s=T / 2, rt_priority=rt_priority)
        except ValueError as e:  # the controller's config does not fit the bus
            raise ConfigError(f"config: {e}") from None
        out_dir = prepare_out_dir(out)
        if warn is not None and (w := tor_warning(ts)):
            warn(w)
        mem = MemoryLog()
        writer = LogWriter(out_dir / "log.mcap", RUNTIME_SCHEMAS | {"/sim": SIM_SCHEMA}, params.log_queue_size,
                           params.log_flush_s, rt_priority=None if rt_priority is None else max(rt_priority - 1, 1))
        rt.log = log = TeeLog(writer, mem)
        log.put("/meta", {"source": "sil", "period_s": T,
                          "meta": json.loads(json.dumps(json_safe(loop.trace.meta), default=str))})
        node = VehicleNode(loop, bus_veh, faults, log, rt_priority)
        try:
            t0 = monotonic() + _START_DELAY_S
            thread = threading.Thread(target=node.run, args=(t0,), name="takeover-vehicle", daemon=True)
            thread.start()  # before the loop: it must not inherit the loop's settings
            shown = threading.Event()
            shower = None
            if status is not None:
                shower = threading.Thread(target=_show_status, args=(node, shown, status), name="takeover-status",
                                          daemon=True)
                shower.start()
            try:
                rc = rt.run(t0)
            finally:
                if rt.stop_reason is not None:  # stopped early (signal, exceptions): the trial is over
                    node.stop = True
                thread.join()
                shown.set()
                if shower is not None:
                    shower.join()
        finally:
            writer.close()
    finally:
        bus_rt.shutdown()
        bus_veh.shutdown()
    if node.error is not None:
        raise node.error
    timing = rt.timing_dict(late_commands=node.late_commands)
    timing["injected"] = dict(node.injector.injected)
    atomic_write_json(out_dir / "timing.json", timing)
    if (rt.stop_reason or "").startswith("signal"):
        return 130, INTERRUPTED
    trace = trace_from_records(mem.records)
    metrics = trial_summary(ts, trace)
    trace.to_parquet(out_dir / "trace.parquet")
    atomic_write_json(out_dir / "metrics.json", metrics)
    return rc, json.dumps(json_safe({k: (round(v, 4) if isinstance(v, float) else v) for k, v in metrics.items()}))
