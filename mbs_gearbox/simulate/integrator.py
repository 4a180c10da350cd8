"""Fixed-step implicit generalized-alpha integration in chunks, streaming sensor data to a sink.

One ``MainSolverImplicitSecondOrder`` is initialised once and advanced chunk by chunk with
``SolveSteps`` (setting ``it.startTime``/``it.endTime``), so the algorithmic accelerations of
generalized-alpha carry over: restarting ``SolveDynamic`` from the last state would recompute initial
accelerations and put a small jump at every chunk boundary. Measured on 1.13.6: ``SolveSteps``
refreshes the Jacobian at every chunk start and the state restarts with 1-ulp differences; for the gear
pair a chunked run differed from a single run by 8e-11 (speeds) and 4e-9 (bearing forces) relative to
the signal scale, well inside the Newton tolerance 1e-8 (with a Jacobian every step: 1e-11 / 1.4e-9, so
the Jacobian refresh is not the main part; speeds of an index-3 drive are angles / (γh), which
amplifies 1-ulp angle differences by ~1e5).

The step hook (``mbs.SetPreStepUserFunction``; it receives the step's end time while the state is still
the start of the step, i.e. the last converged state at ``t − h``) samples the sensor set and checks
for non-finite or exploding velocities. Because Exudyn's time is already ``t`` there, samplers get the
sample time as an argument and must not rely on time-dependent Exudyn outputs (see ``Drive.torque``).
While it integrates, SIGINT and SIGTERM only set :attr:`Simulation.stop` (:func:`.interruption.stop_after_step`);
the hook reads it and stops Exudyn after the step, and the run raises :class:`~.interruption.Interrupted` once
the samples are drained.

Restart: :meth:`Simulation.state` at the end of a chunk is everything the next chunk starts from (ODE2
coordinates, velocities, accelerations, generalized-alpha's algorithmic accelerations, algebraic, ODE1 and
data coordinates, the time and the sensor clock; ``SolveSteps`` refreshes the Jacobian at every chunk start,
so there is no Newton state to carry). ``Simulation(..., start=state)`` on a system built the same way
continues from it: the solver is initialised without computing initial accelerations, with the algorithmic
accelerations as the initial ones (Exudyn copies the initial accelerations into them and has no setter),
then the current accelerations and algebraic coordinates are set. A run resumed at a chunk boundary repeats
the uninterrupted run's chunks, bit for bit.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import exudyn as exu
import numpy as np
from tqdm import tqdm

from mbs_gearbox.mbs.sensors import SensorSet, Sink
from mbs_gearbox.simulate.interruption import Interrupted, StopRequest, stop_after_step
from mbs_gearbox.threads import one_blas_thread

LoadProbe = Callable[[exu.MainSystem], float]
"""``probe(mbs) -> |load|`` of one element at the current state [N] (for failure reports)."""


def step_size_for(f_max: float, steps_per_period: int = 20) -> float:
    """Step [s] giving ``steps_per_period`` steps per period of the highest frequency f_max [Hz].

    Examples
    --------
    >>> step_size_for(5000.0)
    1e-05
    """
    if not f_max > 0:
        raise ValueError(f"f_max must be > 0 Hz, got {f_max}")
    if steps_per_period < 10:
        raise ValueError(f"steps_per_period must be >= 10, got {steps_per_period}")
    return 1.0 / (steps_per_period * f_max)


@dataclass(frozen=True)
class IntegratorSettings:
    """Solver settings.

    Attributes
    ----------
    step : float
        Fixed step [s] (``adaptiveStep=False``); see :func:`step_size_for`.
    spectral_radius : float
        Generalized-alpha ρ∞ in (0, 1]; 1 = no numerical damping (not allowed with index-3
        constraints such as the ``"constraint"`` drive or rigid joints).
    chunk : float
        Simulated time per chunk [s]; buffers are drained and flushed after each chunk.
    relative_tolerance, absolute_tolerance : float
        Newton tolerances (``newton.relativeTolerance``, ``newton.absoluteTolerance`` [N]). The
        Exudyn default absolute 1e-10 N is below the round-off floor of stiff connectors between
        spinning bodies (k_rot · eps · |θ_abs|: relative angles come from absolute spin angles), which
        made Newton fail after ~2 rad of spin with a 1e7 N m/rad joint; 1e-6 N is far below any
        physical force here.
    modified_newton : bool
        ``newton.useModifiedNewton`` (Jacobian reused while it converges; the 1.13 default).
    max_modified_newton_iterations : int
        ``newton.maxModifiedNewtonIterations`` before the Jacobian is refreshed.
    max_iterations : int
        ``newton.maxIterations``.

    max_velocity : float
        A state with any |ODE2 velocity| above this [m/s, rad/s] counts as exploded.
    progress : bool
        Show a tqdm bar on stderr.
    """

    step: float
    spectral_radius: float = 0.9
    chunk: float = 0.01
    relative_tolerance: float = 1e-8
    absolute_tolerance: float = 1e-6
    modified_newton: bool = True
    max_modified_newton_iterations: int = 8
    max_iterations: int = 25
    max_velocity: float = 1e5
    progress: bool = True

    def __post_init__(self):
        if not self.step > 0:
            raise ValueError(f"step must be > 0 s, got {self.step}")
        if not 0 < self.spectral_radius <= 1:
            raise ValueError(f"spectral_radius must be in (0, 1], got {self.spectral_radius}")
        if not self.chunk >= self.step:
            raise ValueError(f"chunk must be >= step ({self.step} s), got {self.chunk}")

    def exudyn_settings(self) -> exu.SimulationSettings:
        ss = exu.SimulationSettings()
        ti = ss.timeIntegration
        ti.generalizedAlpha.spectralRadius = self.spectral_radius
        ti.adaptiveStep = False
        ti.verboseMode = 0
        ti.newton.useModifiedNewton = self.modified_newton
        ti.newton.relativeTolerance = self.relative_tolerance
        ti.newton.absoluteTolerance = self.absolute_tolerance
        ti.newton.maxModifiedNewtonIterations = self.max_modified_newton_iterations
        ti.newton.maxIterations = self.max_iterations
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = 1e30  # sensors are read by the SensorSet, never written
        return ss


class SimulationFailure(RuntimeError):
    """Raised when the solver fails or the state explodes; data up to the failure is in the sink."""

    def __init__(self, message: str, time: float, step: float, element: str | None):
        super().__init__(message)
        self.time = time
        self.step = step
        self.element = element


#: the coordinate vectors of a :class:`SolverState`
STATE_COORDINATES = ("ode2", "ode2_t", "ode2_tt", "a_algorithmic", "ae", "ode1", "data")


@dataclass(frozen=True)
class SolverState:
    """A converged state at the end of a chunk, as :meth:`Simulation.state` returns it.

    Attributes
    ----------
    time : float
        Simulated time [s].
    coordinates : dict of str -> ndarray
        The vectors of :data:`STATE_COORDINATES` (current configuration).
    sensor_clock : float
        Time of the next sample of the sensor set [s].
    summary : dict
        :class:`RunSummary` fields so far.
    """

    time: float
    coordinates: dict[str, np.ndarray]
    sensor_clock: float
    summary: dict


@dataclass
class RunSummary:
    """Step counts and Newton statistics of everything run so far."""

    steps: int = 0
    newton_iterations: int = 0
    jacobian_updates: int = 0
    simulated_time: float = 0.0
    wall_time: float = 0.0
    samples: int = 0
    chunks: int = 0
    settling: list = field(default_factory=list)

    @property
    def us_per_step(self) -> float:
        return 1e6 * self.wall_time / self.steps if self.steps else float("nan")

    def as_dict(self) -> dict:
        d = {
            k: getattr(self, k)
            for k in (
                "steps",
                "newton_iterations",
                "jacobian_updates",
                "simulated_time",
                "wall_time",
                "samples",
                "chunks",
                "settling",
            )
        }
        d["us_per_step"] = self.us_per_step
        d["newton_iterations_per_step"] = self.newton_iterations / self.steps if self.steps else float("nan")
        return d


class Simulation:
    """Integrates an assembled ``MainSystem`` from its initial state in fixed steps and chunks.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        Assembled system (the sensors of ``sensors`` already added).
    settings : IntegratorSettings
    sensors : SensorSet
        Sensors to sample; drained into ``sink`` after every chunk.
    sink : Sink
        Receives the data (``add_group`` is called here for every group).
    load_probes : dict of str -> LoadProbe
        Elements whose |load| is reported when the run fails.
    start : SolverState, optional
        Continue from this state (of a system built the same way) instead of the initial state.
    on_chunk : callable, optional
        ``on_chunk(sim)`` after every recorded chunk, once its samples are flushed to ``sink`` (a run writes
        its restart state there).

    Examples
    --------
    >>> sim = Simulation(mbs, IntegratorSettings(step=1e-5), sensors, sink)   # doctest: +SKIP
    >>> sim.run(0.5); sim.summary.as_dict()                                  # doctest: +SKIP
    """

    def __init__(
        self,
        mbs: exu.MainSystem,
        settings: IntegratorSettings,
        sensors: SensorSet,
        sink: Sink,
        load_probes: dict[str, LoadProbe] | None = None,
        start: SolverState | None = None,
        on_chunk: Callable[["Simulation"], None] | None = None,
    ):
        self.mbs = mbs
        self.settings = settings
        self.sensors = sensors
        self.sink = sink
        self.load_probes = dict(load_probes or {})
        self.on_chunk = on_chunk
        #: set ``stop.signal`` (a signal handler does) to stop after the current step
        self.stop = StopRequest()
        self.summary = RunSummary()
        self.time = 0.0
        self._recording = True
        self._monitor: Callable[[exu.MainSystem], float] | None = None
        self._monitor_values: list[float] = []
        self._failure: str | None = None
        self._failure_time: float | None = None
        self._ss = settings.exudyn_settings()
        # InitializeSolver needs a step: one chunk's worth; SolveSteps keeps h = chunk/numberOfSteps
        self._steps_per_chunk = max(1, int(round(settings.chunk / settings.step)))
        self._ss.timeIntegration.endTime = self._steps_per_chunk * settings.step
        self._ss.timeIntegration.numberOfSteps = self._steps_per_chunk
        mbs.SetPreStepUserFunction(self._hook)
        self._solver = exu.MainSolverImplicitSecondOrder()
        if start is not None:
            self._set_initial(start)
        if not self._solver.InitializeSolver(mbs, self._ss):
            raise SimulationFailure(
                f"solver initialisation failed: {self._solver.GetErrorString()}", 0.0, settings.step, None
            )
        sensors.register(sink)
        if start is None:
            self.sensors.maybe_sample(mbs, 0.0, settings.step)
        else:
            self._set_current(start)

    def _set_initial(self, start: SolverState) -> None:
        sd, initial, c = self.mbs.systemData, exu.ConfigurationType.Initial, start.coordinates
        sizes = {"ode2": sd.ODE2Size(), "ae": sd.AEsize(), "ode1": sd.ODE1Size(), "data": sd.DataSize()}
        got = {k: len(c[k]) for k in sizes}
        if got != sizes:
            raise ValueError(f"the restart state does not fit this system: sizes {got}, the system has {sizes}")
        sd.SetODE2Coordinates(c["ode2"], configuration=initial)
        sd.SetODE2Coordinates_t(c["ode2_t"], configuration=initial)
        # InitializeSolver copies the initial accelerations into the algorithmic ones
        sd.SetODE2Coordinates_tt(c["a_algorithmic"], configuration=initial)
        ga = self._ss.timeIntegration.generalizedAlpha
        ga.computeInitialAccelerations, ga.resetAccelerations = False, False

    def _set_current(self, start: SolverState) -> None:
        sd, current, c = self.mbs.systemData, exu.ConfigurationType.Current, start.coordinates
        sd.SetODE2Coordinates_tt(c["ode2_tt"], configuration=current)
        if len(c["ae"]):
            sd.SetAECoordinates(c["ae"], configuration=current)
        if len(c["ode1"]):
            sd.SetODE1Coordinates(c["ode1"], configuration=current)
        if len(c["data"]):
            sd.SetDataCoordinates(c["data"], configuration=current)
        self.time = float(start.time)
        self.sensors.clock = start.sensor_clock
        self.summary = RunSummary(**start.summary)

    def state(self) -> SolverState:
        """The current (end-of-chunk) state; see the module docstring."""
        sd = self.mbs.systemData
        coords = {
            "ode2": sd.GetODE2Coordinates(),
            "ode2_t": sd.GetODE2Coordinates_t(),
            "ode2_tt": sd.GetODE2Coordinates_tt(),
            "a_algorithmic": self._solver.GetAAlgorithmic(),
            "ae": sd.GetAECoordinates(),
            "ode1": sd.GetODE1Coordinates(),
            "data": sd.GetDataCoordinates(),
        }
        summary = {k: getattr(self.summary, k) for k in RunSummary.__dataclass_fields__}
        summary["settling"] = [list(x) for x in summary["settling"]]
        coords = {k: np.array(v, dtype=float) for k, v in coords.items()}
        return SolverState(self.time, coords, float(self.sensors.clock), summary)

    def _hook(self, mbs: exu.MainSystem, t: float) -> bool:
        h = self.settings.step
        t0 = t - h  # the state is still the start of this step
        v = mbs.systemData.GetODE2Coordinates_t()
        vmax = float(np.abs(v).max()) if len(v) else 0.0  # (the method: ~2 µs a step less than np.max)
        if not np.isfinite(vmax):
            self._failure, self._failure_time = "non-finite state (NaN/inf velocities)", t0
            return False
        if vmax > self.settings.max_velocity:
            self._failure = (
                f"exploding state: max |velocity| = {vmax:.3g} > max_velocity = {self.settings.max_velocity:.3g}"
            )
            self._failure_time = t0
            return False
        if self._recording:
            self.sensors.maybe_sample(mbs, t0, h, v)
        if self._monitor is not None:
            self._monitor_values.append(self._monitor(mbs))
        # a signal asked to stop: Exudyn completes this step and stops, _chunks raises Interrupted
        return self.stop.signal is None

    def _most_loaded(self) -> tuple[str | None, float]:
        best, val = None, -1.0
        for name, probe in self.load_probes.items():
            try:
                f = abs(float(probe(self.mbs)))
            except Exception:  # a broken state must not hide the original failure
                continue
            if not np.isfinite(f):
                return name, f
            if f > val:
                best, val = name, f
        return best, val

    def _fail(self, reason: str):
        self.summary.samples += self.sensors.drain_to(self.sink)
        self.sink.flush()
        name, val = self._most_loaded()
        t = self._failure_time if self._failure_time is not None else float(self._solver.it.currentTime)
        loaded = f"most loaded element: {name} (|load| = {val:.4g})" if name else "no load probes registered"
        msg = (
            f"simulation failed at t = {t:.9g} s (last step size {self.settings.step:.3g} s): "
            f"{reason}; {loaded}; data up to the failure was flushed to the sink"
        )
        raise SimulationFailure(msg, t, self.settings.step, name)

    def _advance(self, t_end: float, bar: tqdm | None) -> None:
        # BLAS on one thread for the drains' small products (mbs_gearbox.threads); a signal stops after the step
        with one_blas_thread(), stop_after_step(self.stop):
            self._chunks(t_end, bar)

    def _chunks(self, t_end: float, bar: tqdm | None) -> None:
        h = self.settings.step
        it = self._solver.it
        while self.time < t_end - 0.5 * h:
            n = min(self._steps_per_chunk, int(round((t_end - self.time) / h)))
            # continue from the solver's own accumulated time (t += h per step), so a chunk boundary
            # does not change the time arithmetic of a single run
            t1 = self.time + n * h
            n0, j0 = it.newtonStepsCount, it.newtonJacobiCount
            it.startTime, it.endTime = self.time, t1
            wall = time.perf_counter()
            try:
                ok = self._solver.SolveSteps(self.mbs, self._ss)
            except Exception as e:  # Exudyn raises for some failures, returns False for others
                ok, self._failure = False, self._failure or f"solver exception: {e}"
            self.summary.wall_time += time.perf_counter() - wall
            done = int(round((it.currentTime - self.time) / h))
            self.summary.steps += max(done, 0)
            self.summary.newton_iterations += it.newtonStepsCount - n0
            self.summary.jacobian_updates += it.newtonJacobiCount - j0
            if self.stop.signal is not None:
                self._interrupted(float(it.currentTime), t_end)
            if not ok or self._failure is not None or abs(it.currentTime - t1) > 0.5 * h:
                self.time = float(it.currentTime)
                err = self._solver.GetErrorString() if hasattr(self._solver, "GetErrorString") else ""
                self._fail(self._failure or f"Newton did not converge ({err.strip() or 'no message'})")
            self.time = float(it.currentTime)
            self.summary.simulated_time = self.time
            self.summary.chunks += 1
            if self._recording:
                self.sensors.maybe_sample(self.mbs, self.time, h)  # end state of the chunk
                self.summary.samples += self.sensors.drain_to(self.sink)
                self.sink.flush()
                if self.on_chunk is not None:
                    self.on_chunk(self)
            if bar is not None:
                # the phase ends on the step grid, up to h/2 past its duration: the bar stops at its total
                bar.update(max(0.0, min(n * h, bar.total - bar.n)))
                bar.set_postfix(steps_per_s=f"{self.summary.steps / max(self.summary.wall_time, 1e-9):.0f}")

    def _interrupted(self, t: float, t_end: float) -> None:
        """Keep what was sampled before the stop (the unfinished chunk) and raise :class:`Interrupted`."""
        self.time = t
        self.summary.simulated_time = t
        if self._recording:
            self.summary.samples += self.sensors.drain_to(self.sink)
            self.sink.flush()
        raise Interrupted(self.stop.signal, f"stopped at t = {t:.6g} s (this phase ends at {t_end:.6g} s)")

    def _bar(self, duration: float, desc: str) -> tqdm | None:
        if not self.settings.progress:
            return None
        return tqdm(
            total=duration,
            desc=desc,
            unit="s",
            file=sys.stderr,
            leave=False,
            bar_format="{desc}: {n:.4f}/{total:.4f} s sim |{bar}| {elapsed}<{remaining} {postfix}",
        )

    def run(self, duration: float, desc: str = "run") -> RunSummary:
        """Integrate ``duration`` seconds further, recording the sensors; returns the summary. ``desc`` labels the
        progress bar."""
        if not duration > 0:
            raise ValueError(f"duration must be > 0 s, got {duration}")
        bar = self._bar(duration, desc)
        try:
            self._advance(self.time + duration, bar)
        finally:
            if bar is not None:
                bar.close()
        return self.summary

    def settle(
        self, signal: Callable[[exu.MainSystem], float], window: float, rel_tol: float = 0.01, max_time: float = 1.0
    ) -> bool:
        """Run unrecorded windows until the RMS of ``signal`` changes by < ``rel_tol`` between windows.

        Parameters
        ----------
        signal : callable
            ``signal(mbs) -> float`` evaluated every step (e.g. a mesh force).
        window : float
            Window length [s]; a multiple of the slowest period of interest.
        rel_tol : float
            |RMS_k − RMS_{k−1}| <= rel_tol · RMS_{k−1} ends the phase.
        max_time : float
            Upper limit of the phase [s].

        Returns
        -------
        bool
            True if settled, False if ``max_time`` was reached first.
        """
        if not (window > 0 and max_time >= window and rel_tol > 0):
            raise ValueError("need window > 0 s, max_time >= window and rel_tol > 0")
        self._recording, self._monitor = False, signal
        prev, t_start, settled = None, self.time, False
        bar = self._bar(max_time, "settle")
        try:
            while self.time - t_start < max_time - 0.5 * self.settings.step:
                self._monitor_values.clear()
                self._advance(self.time + window, bar)
                rms = float(np.sqrt(np.mean(np.square(self._monitor_values))))
                self.summary.settling.append((self.time, rms))
                if prev is not None and abs(rms - prev) <= rel_tol * abs(prev):
                    settled = True
                    break
                prev = rms
        finally:
            self._recording, self._monitor = True, None
            self.sensors.reset_clock()
            if bar is not None:
                bar.close()
        return settled

    def finalize(self) -> dict:
        """Close the solver; returns the summary as a dict."""
        self._solver.FinalizeSolver(self.mbs, self._ss)
        self.mbs.SetPreStepUserFunction(0)
        return self.summary.as_dict()
