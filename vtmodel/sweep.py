"""Sweeps of engine speed and design parameters, run on Dask, resumable.

A sweep is a list of :class:`Case` objects: an engine variant (``scenario``), an
engine speed [rpm], design changes given as dotted parameter paths (for example
``{"spring.preload": 60.0}``, applied with nested ``dataclasses.replace`` so
that every change is validated again), the contact model and the remaining
keyword arguments of the simulate function (``settings``).

:func:`run_sweep` runs the cases on a ``distributed.LocalCluster`` (one worker
process per core, one thread each), on an existing scheduler given by address,
on a ``distributed.Client`` or, with ``scheduler="synchronous"``, one after the
other in this process.  Layout of the results folder::

    <results_dir>/index.json        every case, its status and its summary (written by the client only)
    <results_dir>/cases/<key>.h5    the full Results of a case (``Results.save``)
    <results_dir>/cases/<key>.json  the case record: status, summary metrics or the error

Both case files are written by the worker to a temporary name and moved into
place with ``os.replace``; the ``.json`` record is written last and marks the
case finished.  A sweep that was killed resumes by skipping every case that
has a record (failed cases too, unless ``retry_failed=True``).  A case that
raises records the exception and its traceback, and the sweep goes on.

Workers write into the results folder themselves, so on several machines it must be on a shared file system;
without one, ``run_sweep(..., shared_filesystem=False)`` makes the workers send each results file back to the
client, which writes it.  Run one sweep per results folder at a time (two sweeps may share finished cases, but
not run the same case concurrently).

The key of a case is a stable hash (SHA-256 of canonical JSON) of scenario,
speed, overrides, contact and settings, so the same case always lands in the
same file, on any machine.

Examples
--------
>>> from vtmodel import sweep
>>> cases = sweep.make_cases("gx160_ohv", [2000.0, 3000.0], designs=sweep.design_grid({"spring.preload": [50, 60]}))
>>> report = sweep.run_sweep(cases, "output/sweep_preload")          # doctest: +SKIP
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime
import difflib
import hashlib
import importlib
import itertools
import json
import numbers
import os
import socket
import tempfile
import time
import traceback
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

from contact import validation as check
from contact.errors import ParameterError

SCHEMA_VERSION = 1
INDEX_NAME = "index.json"
CASES_DIR = "cases"
CONTACTS = ("hertz", "ehl")
STATUS_OK = "ok"
STATUS_FAILED = "failed"
STATUS_PENDING = "pending"
SYNCHRONOUS = "synchronous"
#: Modules that register a contact law with ``vtmodel.contact_laws`` when imported (imported on the worker).
CONTACT_PROVIDERS = {"ehl": "vtmodel.coupling"}
#: Parameter paths that a design change may not set (the sweep owns the engine speed).
RESERVED_PATHS = ("operating_point.cam_speed",)


# --- cases ---------------------------------------------------------------------------------------------------


def _canonical_value(field: str, value):
    """A JSON-safe form of an override or setting value (numpy scalars become Python numbers)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return check.finite(field, value)
    if isinstance(value, Mapping):
        return _Options(sorted((str(k), _canonical_value(f"{field}[{k!r}]", v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_canonical_value(f"{field}[{i}]", item) for i, item in enumerate(value))
    raise ParameterError(field, value, "", "a number, string, bool, None, or a list or mapping of those (JSON-safe)")


class _Options(tuple):
    """A mapping inside a case (sorted ``(name, value)`` pairs, hashable); a dict again in JSON and for simulate."""


def _canonical_pairs(kind: str, mapping) -> tuple:
    if mapping is None:
        return ()
    items = mapping.items() if isinstance(mapping, Mapping) else mapping
    pairs = {}
    for item in items:
        try:
            name, value = item
        except (TypeError, ValueError):
            raise ParameterError(kind, item, "", "a mapping or (name, value) pairs") from None
        if not isinstance(name, str) or not name:
            raise ParameterError(f"{kind} name", name, "", "a non-empty string")
        pairs[name] = _canonical_value(f"{kind}[{name!r}]", value)
    return tuple(sorted(pairs.items()))


def _json_ready(value):
    if isinstance(value, _Options):
        return {name: _json_ready(item) for name, item in value}
    if isinstance(value, tuple):
        return [_json_ready(v) for v in value]
    return value


def _python_value(value):
    """The value handed to ``simulate`` or ``dataclasses.replace``: mappings as dicts, sequences as tuples."""
    if isinstance(value, _Options):
        return {name: _python_value(item) for name, item in value}
    if isinstance(value, tuple):
        return tuple(_python_value(v) for v in value)
    return value


@dataclasses.dataclass(frozen=True)
class Case:
    """One simulation of a sweep.

    Parameters
    ----------
    scenario : str
        Engine variant: a name of :mod:`vtmodel.engines` (``"gx160_ohv"``) or ``"module:function"`` returning an
        ``EngineParameters``.
    engine_speed_rpm : float
        Crankshaft speed [rpm], in (0, 30000].
    overrides : mapping or tuple of (str, value)
        Design changes as dotted parameter paths, e.g. ``{"spring.preload": 60.0}`` [SI units of each field].
        Stored sorted; an integer and the equal float give the same key.
    contact : str
        ``"hertz"`` or ``"ehl"``.
    settings : mapping or tuple of (str, value)
        Further keyword arguments of the simulate function (``revolutions``, step settings, ...).
    """

    scenario: str
    engine_speed_rpm: float
    overrides: tuple = ()
    contact: str = "hertz"
    settings: tuple = ()

    def __post_init__(self):
        if not isinstance(self.scenario, str) or not self.scenario:
            raise ParameterError("Case.scenario", self.scenario, "", "an engine name or 'module:function'")
        speed = check.in_range("Case.engine_speed_rpm", self.engine_speed_rpm, "rpm", 0.0, 30000.0,
                               low_inclusive=False)
        object.__setattr__(self, "engine_speed_rpm", speed)
        check.choice("Case.contact", self.contact, CONTACTS)
        object.__setattr__(self, "overrides", _canonical_pairs("Case.overrides", self.overrides))
        settings = _canonical_pairs("Case.settings", self.settings)
        for name, _ in settings:
            if name in ("engine_speed_rpm", "contact", "params"):
                raise ParameterError(f"Case.settings[{name!r}]", name, "", "not engine_speed_rpm, contact or params",
                                     "those are fields of the case")
        object.__setattr__(self, "settings", settings)
        for path, value in self.overrides:
            if path in RESERVED_PATHS:
                raise ParameterError(f"Case.overrides[{path!r}]", value, "", "a design parameter",
                                     "the engine speed is set by Case.engine_speed_rpm")

    def to_dict(self) -> dict:
        """Plain JSON-safe description (the inverse of :meth:`from_dict`)."""
        return {
            "scenario": self.scenario,
            "engine_speed_rpm": self.engine_speed_rpm,
            "overrides": {name: _json_ready(value) for name, value in self.overrides},
            "contact": self.contact,
            "settings": {name: _json_ready(value) for name, value in self.settings},
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> Case:
        """Rebuild a case from :meth:`to_dict` output."""
        return cls(scenario=data["scenario"], engine_speed_rpm=data["engine_speed_rpm"],
                   overrides=data.get("overrides") or (), contact=data.get("contact", "hertz"),
                   settings=data.get("settings") or ())

    @property
    def key(self) -> str:
        """Stable 16-hex-digit identifier of the case (SHA-256 of its canonical JSON)."""
        return _stable_hash({"schema": SCHEMA_VERSION, **self.to_dict()})

    @property
    def design_key(self) -> str:
        """Identifier of everything but the speed: cases on one speed curve share it."""
        data = self.to_dict()
        data.pop("engine_speed_rpm")
        return _stable_hash({"schema": SCHEMA_VERSION, **data})

    @property
    def design_label(self) -> str:
        """Short human-readable label of the design (scenario, contact, overrides)."""
        changes = ", ".join(f"{name}={_json_ready(value)}" for name, value in self.overrides)
        return f"{self.scenario} [{self.contact}]" + (f" {changes}" if changes else "")

    @property
    def label(self) -> str:
        """Design label with the engine speed."""
        return f"{self.design_label} @ {self.engine_speed_rpm:g} rpm"

    def parameters(self):
        """The case's ``EngineParameters`` at its engine speed, overrides applied (validated)."""
        params = apply_overrides(load_scenario(self.scenario), {k: _python_value(v) for k, v in self.overrides})
        return params.with_engine_speed(self.engine_speed_rpm)


def _hash_form(value):
    """Integers as floats, so that 60 and 60.0 give one key."""
    if isinstance(value, dict):
        return {k: _hash_form(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_hash_form(v) for v in value]
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _stable_hash(data) -> str:
    text = json.dumps(_hash_form(data), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def load_scenario(name: str):
    """The ``EngineParameters`` of a scenario name.

    Parameters
    ----------
    name : str
        A name of :func:`vtmodel.engines.available`, or ``"package.module:function"`` (a function without
        arguments returning ``EngineParameters``; it must be importable on every worker).
    """
    from . import engines

    if ":" in name:
        module_name, _, function_name = name.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), function_name)
        except (ImportError, AttributeError) as error:
            raise ParameterError("scenario", name, "", "an engine name or an importable 'module:function'",
                                 str(error)) from None
        return factory()
    return engines.get(name)


# --- dotted parameter paths ----------------------------------------------------------------------------------


def parameter_paths(params) -> tuple:
    """Every dotted path to a leaf field of a (nested) parameter dataclass, sorted.

    Leaves are fields whose value is not itself a dataclass (numbers, strings, cam laws, ...); a subsystem that
    is ``None`` in this layout (``pushrod`` of a bucket engine) is a leaf too.
    """
    paths = []

    def walk(obj, prefix):
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            path = prefix + f.name
            if dataclasses.is_dataclass(value) and not isinstance(value, type):
                walk(value, path + ".")
            else:
                paths.append(path)

    walk(params, "")
    return tuple(sorted(paths))


def _unknown_path(path: str, params, detail: str = "") -> ParameterError:
    known = parameter_paths(params)
    close = difflib.get_close_matches(path, known, n=4, cutoff=0.5)
    if not close:
        tail = path.rsplit(".", 1)[-1]
        close = [p for p in known if p.rsplit(".", 1)[-1] == tail][:4]
    hint = f"best matches: {', '.join(close)}" if close else f"see vtmodel.sweep.parameter_paths ({len(known)} paths)"
    if detail:
        hint = f"{detail}; {hint}"
    return ParameterError("parameter path", path, "", "a dotted path to a parameter field", hint)


def _replace_path(obj, names, value, full_path, root):
    name = names[0]
    if not dataclasses.is_dataclass(obj) or name not in {f.name for f in dataclasses.fields(obj)}:
        raise _unknown_path(full_path, root)
    if len(names) == 1:
        current = getattr(obj, name)
        if dataclasses.is_dataclass(current) and not isinstance(value, type(current)):
            raise _unknown_path(full_path, root, f"{full_path!r} is a group of parameters, not one value")
        return dataclasses.replace(obj, **{name: value})
    child = getattr(obj, name)
    if child is None:
        raise ParameterError("parameter path", full_path, "", "a field present in this layout",
                             f"{'.'.join(names[:1])} is None for {type(obj).__name__} of this engine")
    return dataclasses.replace(obj, **{name: _replace_path(child, names[1:], value, full_path, root)})


def apply_overrides(params, overrides: Mapping[str, object] | None):
    """Copy ``params`` with design changes given as dotted paths, through nested ``dataclasses.replace``.

    Parameters
    ----------
    params : EngineParameters
        Any frozen parameter dataclass.
    overrides : mapping of str to value
        ``{"spring.preload": 60.0, "valve.mass": 0.025}``; values in the SI unit of each field.

    Returns
    -------
    EngineParameters
        The changed copy; each replaced dataclass is validated again on construction.

    Raises
    ------
    ParameterError
        For an unknown path (with the best-matching known paths), a path through a subsystem that is ``None``,
        or a value outside the field's allowed range (from the dataclass's own validation).
    """
    for path, value in (overrides or {}).items():
        if not isinstance(path, str) or not path or any(not part for part in path.split(".")):
            raise _unknown_path(str(path), params)
        params = _replace_path(params, path.split("."), value, path, params)
    return params


def design_grid(axes: Mapping[str, Sequence]) -> list:
    """All combinations of design values: ``{"spring.preload": [50, 60], "valve.mass": [0.02, 0.03]}`` -> 4 dicts.

    Parameters
    ----------
    axes : mapping of str to sequence
        Dotted parameter path -> values to try [SI unit of the field].

    Returns
    -------
    list of dict
        One overrides dict per combination, in row-major order (last axis fastest).
    """
    names = list(axes)
    for name in names:
        values = axes[name]
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable) or len(list(values)) == 0:
            raise ParameterError(f"design axis {name!r}", values, "", "a non-empty sequence of values")
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*(list(axes[n]) for n in names))]


def make_cases(scenario: str, speeds_rpm: Sequence[float], designs: Sequence[Mapping] | None = None, *,
               contact: str = "hertz", settings: Mapping | None = None, validate: bool = True) -> list:
    """The cases of a speed x design sweep.

    Parameters
    ----------
    scenario : str
        Engine variant (see :class:`Case`).
    speeds_rpm : sequence of float
        Engine speeds [rpm].
    designs : sequence of mapping, optional
        Overrides of each design (dotted paths, see :func:`design_grid`); default: the scenario as it is.
    contact : str
        ``"hertz"`` or ``"ehl"``.
    settings : mapping, optional
        Further keyword arguments of the simulate function, the same for every case.
    validate : bool
        Build each design's parameters once here, so an unknown path or a bad value fails before anything runs.

    Returns
    -------
    list of Case
        Design-major order, duplicates removed.
    """
    speeds = check.finite_array("speeds_rpm", speeds_rpm, "rpm")
    designs = [{}] if designs is None else list(designs)
    if not designs:
        raise ParameterError("designs", designs, "", "at least one design (an empty dict is the baseline)")
    cases, seen = [], set()
    for design in designs:
        if validate:
            apply_overrides(load_scenario(scenario), dict(design))
        for speed in speeds:
            case = Case(scenario, float(speed), overrides=design, contact=contact, settings=settings)
            if case.key not in seen:
                seen.add(case.key)
                cases.append(case)
    return cases


# --- one case on a worker ------------------------------------------------------------------------------------


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, flush it to disk, then ``os.replace`` it into place."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _atomic_write_json(path: Path, data) -> None:
    _atomic_write(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False).encode("utf-8"))


def _cases_dir(results_dir) -> Path:
    return Path(results_dir) / CASES_DIR


def record_path(results_dir, key: str) -> Path:
    """Path of the JSON record of case ``key``."""
    return _cases_dir(results_dir) / f"{key}.json"


def results_path(results_dir, key: str) -> Path:
    """Path of the HDF5 results file of case ``key``."""
    return _cases_dir(results_dir) / f"{key}.h5"


def _resolve_simulate(simulate):
    if simulate is not None:
        return simulate
    from .simulation import simulate as default

    return default


def _failure_record(case: Case, error: BaseException, tb: str, elapsed: float | None, where: str) -> dict:
    return {
        "schema": SCHEMA_VERSION, "key": case.key, "case": case.to_dict(), "status": STATUS_FAILED,
        "summary": None, "results_file": None,
        "error": {"type": type(error).__name__, "message": str(error), "traceback": tb, "where": where},
        "elapsed_s": elapsed, "worker": f"{socket.gethostname()}:{os.getpid()}", "finished_at": _now(),
    }


def _accepts(function, name) -> bool:
    import inspect

    try:
        return name in inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False


def _in_dask_worker() -> bool:
    """Whether this code runs inside a Dask worker (which already uses one process per core)."""
    try:
        from distributed import get_worker
    except ImportError:
        return False
    try:
        get_worker()
    except ValueError:
        return False
    return True


def run_case(case: Case, results_dir, simulate: Callable | None = None, *, ship_files: bool = False) -> dict:
    """Run one case, write its results and record atomically, return the record (never raises for the case).

    Parameters
    ----------
    case : Case
    results_dir : str or Path
        The sweep's results folder.
    simulate : callable, optional
        ``simulate(params, *, engine_speed_rpm, contact, **settings) -> Results`` (default ``vtmodel.simulate``);
        it must be picklable (a module-level function) to run on Dask workers.
    ship_files : bool
        For workers without access to ``results_dir``: write nothing there; run in a local temporary folder and
        return the results file's bytes in the record under ``"payload"`` (the client writes both files).

    Returns
    -------
    dict
        The record written to ``cases/<key>.json``: ``status`` (``"ok"`` or ``"failed"``), ``summary`` (scalar
        metrics, see :func:`vtmodel.sweep_analysis.summarize_results`), ``results_file``, ``error``,
        ``elapsed_s`` (wall) and, for a finished case, ``cpu_s`` (CPU time of the worker process) [s].
    """
    if ship_files:
        with tempfile.TemporaryDirectory(prefix="vtsweep_") as local:
            record = run_case(case, local, simulate)
            path = results_path(local, case.key)
            record["payload"] = path.read_bytes() if record["status"] == STATUS_OK else None
        return record
    from .sweep_analysis import summarize_results

    started, cpu_started = time.perf_counter(), time.process_time()
    cases_dir = _cases_dir(results_dir)
    cases_dir.mkdir(parents=True, exist_ok=True)
    final = results_path(results_dir, case.key)
    tmp = final.with_name(f".{case.key}.{uuid.uuid4().hex}.tmp.h5")
    try:
        params = case.parameters()
        if case.contact in CONTACT_PROVIDERS:
            importlib.import_module(CONTACT_PROVIDERS[case.contact])
        settings = {k: _python_value(v) for k, v in case.settings}
        run = _resolve_simulate(simulate)
        if case.contact == "ehl" and _in_dask_worker() and _accepts(run, "contact_options"):
            # one worker process per core already: no extra threads for the stress post-processing
            settings["contact_options"] = {"stress_workers": 1, **(settings.get("contact_options") or {})}
        results = run(params, engine_speed_rpm=case.engine_speed_rpm, contact=case.contact, **settings)
        summary = summarize_results(results, params=params, engine_speed_rpm=case.engine_speed_rpm)
        results.save(str(tmp))
        os.replace(tmp, final)
        record = {
            "schema": SCHEMA_VERSION, "key": case.key, "case": case.to_dict(), "status": STATUS_OK,
            "summary": summary, "results_file": f"{CASES_DIR}/{final.name}", "error": None,
            "elapsed_s": time.perf_counter() - started, "cpu_s": time.process_time() - cpu_started,
            "worker": f"{socket.gethostname()}:{os.getpid()}", "finished_at": _now(),
        }
    except Exception as error:  # noqa: BLE001 - a failed case is recorded, the sweep goes on
        record = _failure_record(case, error, traceback.format_exc(), time.perf_counter() - started, "worker")
    finally:
        if tmp.exists():
            tmp.unlink()
    _atomic_write_json(record_path(results_dir, case.key), record)
    return record


def _check_settings(simulate, cases) -> None:
    """Fail before running anything if a setting is not a keyword of ``simulate`` (best matches named)."""
    import inspect

    parameters = inspect.signature(_resolve_simulate(simulate)).parameters.values()
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters):
        return
    known = [p.name for p in parameters if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
    for name in sorted({name for case in cases for name, _ in case.settings}):
        if name not in known:
            close = difflib.get_close_matches(name, known, n=3)
            raise ParameterError("Case.settings", name, "", "a keyword argument of the simulate function",
                                 f"best matches: {', '.join(close)}" if close else f"known: {', '.join(known)}")


def _warm_worker() -> bool:
    """Import the simulation stack and the contact laws on a worker before its first case."""
    for module in ("vtmodel.sweep_analysis", "vtmodel.simulation", *CONTACT_PROVIDERS.values()):
        with contextlib.suppress(ImportError):
            importlib.import_module(module)
    return True


# --- the sweep on the client ---------------------------------------------------------------------------------


def read_records(results_dir) -> dict:
    """Every finished case record in ``results_dir`` (key -> record); unreadable records are skipped."""
    records = {}
    cases_dir = _cases_dir(results_dir)
    if not cases_dir.is_dir():
        return records
    for path in sorted(cases_dir.glob("*.json")):
        if path.name.startswith("."):
            continue
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(record, dict) and record.get("key") == path.stem:
            records[path.stem] = record
    return records


def read_index(results_dir) -> dict:
    """The ``index.json`` of a results folder (``{"schema", "updated_at", "cases": {key: entry}}``)."""
    path = Path(results_dir) / INDEX_NAME
    if not path.is_file():
        raise ParameterError("results_dir", str(results_dir), "", f"a sweep results folder with {INDEX_NAME}")
    return json.loads(path.read_text(encoding="utf-8"))


def _index_entry(record: dict) -> dict:
    return {name: record.get(name) for name in ("case", "status", "summary", "results_file", "error", "elapsed_s")}


def _write_index(results_dir, entries: dict, metadata: Mapping | None) -> None:
    data = {"schema": SCHEMA_VERSION, "updated_at": _now(), "metadata": dict(metadata or {}),
            "counts": {status: sum(1 for e in entries.values() if e["status"] == status)
                       for status in (STATUS_OK, STATUS_FAILED, STATUS_PENDING)},
            "cases": entries}
    _atomic_write_json(Path(results_dir) / INDEX_NAME, data)


def _store_shipped(results_dir, record: dict) -> None:
    """Write a record returned with ``ship_files=True`` (and its results file) into ``results_dir``."""
    payload = record.pop("payload", None)
    if payload is not None:
        _atomic_write(results_path(results_dir, record["key"]), payload)
    _atomic_write_json(record_path(results_dir, record["key"]), record)


def _remove_stale_temporaries(results_dir, keys) -> None:
    """Temporary files that a killed sweep left behind for the cases about to run."""
    for key in keys:
        for path in _cases_dir(results_dir).glob(f".{key}.*.tmp*"):
            with contextlib.suppress(FileNotFoundError):
                path.unlink()


@dataclasses.dataclass
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    results_dir : Path
    records : dict
        key -> record of every case of this sweep (finished now or before).
    computed, skipped, failed : list of str
        Keys run now, keys found finished and skipped, keys whose record says failed (now or before).
    elapsed_s : float
        Wall time of :func:`run_sweep` [s].
    """

    results_dir: Path
    records: dict
    computed: list
    skipped: list
    failed: list
    elapsed_s: float

    def ok_records(self) -> list:
        """Records of the successful cases."""
        return [r for r in self.records.values() if r["status"] == STATUS_OK]


@contextlib.contextmanager
def open_client(scheduler=None, *, n_workers: int | None = None):
    """A Dask client for a sweep; yields ``None`` for ``scheduler="synchronous"``.

    Parameters
    ----------
    scheduler : None, str or distributed.Client
        ``None``: start a ``LocalCluster`` on 127.0.0.1 (worker processes, one thread each, no dashboard) and
        stop it on exit; ``"synchronous"``: no Dask, cases run in this process; an address
        (``"tcp://host:8786"``): connect to that scheduler; a ``Client``: use it as it is (not closed here).
    n_workers : int, optional
        Workers of the local cluster (default: one per core, ``os.cpu_count()``).
    """
    if scheduler == SYNCHRONOUS:
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ParameterError("scheduler", scheduler, "", "'synchronous' without dask installed",
                             "install the 'sweep' extra: pip install 'valvetrain[sweep]'") from None
    if isinstance(scheduler, Client):
        yield scheduler
        return
    if scheduler is None:
        workers = n_workers if n_workers is not None else (os.cpu_count() or 1)
        workers = int(check.in_range("n_workers", workers, "-", 1, 1024))
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None, silence_logs=40) as cluster, Client(cluster) as client:
            yield client
        return
    if not isinstance(scheduler, str):
        raise ParameterError("scheduler", scheduler, "", "None, 'synchronous', an address or a distributed.Client")
    with Client(scheduler) as client:
        yield client


def worker_count(client) -> int:
    """Worker threads available to a client (1 for the synchronous runner)."""
    if client is None:
        return 1
    return max(1, sum(client.nthreads().values()))


def run_sweep(cases: Sequence[Case], results_dir, *, simulate: Callable | None = None, scheduler=None,
              n_workers: int | None = None, progress: bool = True, retry_failed: bool = False,
              shared_filesystem: bool = True, metadata: Mapping | None = None,
              progress_label: str = "sweep") -> SweepReport:
    """Run ``cases``, skipping those already finished in ``results_dir``; each result goes to its own file.

    Parameters
    ----------
    cases : sequence of Case
    results_dir : str or Path
        Results folder (created); see the module docstring for its layout.
    simulate : callable, optional
        Simulation function (default ``vtmodel.simulate``); module-level so that workers can unpickle it.
    scheduler : None, str or distributed.Client
        Where to run, see :func:`open_client`.
    n_workers : int, optional
        Workers of the local cluster (default one per core).
    progress : bool
        Show a tqdm progress bar on stderr.
    retry_failed : bool
        Run cases again whose record says failed (default: keep the recorded error and skip them).
    shared_filesystem : bool
        True (default): workers write into ``results_dir`` themselves, which they must see at the same path (one
        machine, or a shared file system).  False: workers send each results file back to this client, which
        writes it (for a remote cluster without shared storage; the files then travel through Dask).
    metadata : mapping, optional
        JSON-safe description of the sweep, stored in the index (the latest sweep's replaces an earlier one).
    progress_label : str
        Text in front of the progress bar.

    Returns
    -------
    SweepReport

    Notes
    -----
    The index is rewritten (atomically) by this client after every finished case, at most twice a second, and
    once at the end; after a kill it is rebuilt from the case records on the next run.
    """
    from tqdm.auto import tqdm

    started = time.perf_counter()
    results_dir = Path(results_dir)
    _cases_dir(results_dir).mkdir(parents=True, exist_ok=True)
    unique = {}
    for case in cases:
        if not isinstance(case, Case):
            raise ParameterError("cases", case, "", "vtmodel.sweep.Case objects")
        unique.setdefault(case.key, case)
    _check_settings(simulate, unique.values())
    existing = read_records(results_dir)
    todo, skipped = [], []
    for key in unique:
        record = existing.get(key)
        finished = record is not None and (
            (record["status"] == STATUS_OK and (results_dir / (record.get("results_file") or "")).is_file())
            or (record["status"] == STATUS_FAILED and not retry_failed))
        (skipped if finished else todo).append(key)
    _remove_stale_temporaries(results_dir, todo)
    entries = {key: _index_entry(record) for key, record in existing.items()}
    for key in todo:
        entries[key] = {"case": unique[key].to_dict(), "status": STATUS_PENDING, "summary": None,
                        "results_file": None, "error": None, "elapsed_s": None}
    _write_index(results_dir, entries, metadata)
    records = {key: existing[key] for key in skipped}
    last_write = time.monotonic()

    def finish(record):
        nonlocal last_write
        records[record["key"]] = record
        entries[record["key"]] = _index_entry(record)
        bar.update(1)
        if record["status"] == STATUS_FAILED:
            bar.set_postfix_str(f"failed: {sum(r['status'] == STATUS_FAILED for r in records.values())}")
        if time.monotonic() - last_write > 0.5:
            _write_index(results_dir, entries, metadata)
            last_write = time.monotonic()

    bar = tqdm(total=len(todo), desc=f"{progress_label} ({len(skipped)} done before)", unit="case",
               disable=not progress, dynamic_ncols=True)
    try:
        with open_client(scheduler, n_workers=n_workers) as client:
            if client is None:
                for key in todo:
                    finish(run_case(unique[key], str(results_dir), simulate))
            elif todo:
                from distributed import as_completed

                client.run(_warm_worker)
                futures = {client.submit(run_case, unique[key], str(results_dir), simulate,
                                         ship_files=not shared_filesystem, key=f"case-{key}", pure=False): key
                           for key in todo}
                try:
                    for future in as_completed(futures):
                        key = futures[future]
                        try:
                            record = future.result()
                        except Exception as error:  # noqa: BLE001 - worker died (KilledWorker, ...)
                            record = _failure_record(unique[key], error, traceback.format_exc(), None, "client")
                            _atomic_write_json(record_path(results_dir, key), record)
                        if not shared_filesystem:
                            _store_shipped(results_dir, record)
                        finish(record)
                finally:
                    client.cancel([f for f in futures if not f.done()])
    finally:
        bar.close()
        _write_index(results_dir, entries, metadata)
    computed = [key for key in todo if key in records]
    failed = [key for key in unique if key in records and records[key]["status"] == STATUS_FAILED]
    return SweepReport(results_dir=results_dir, records=records, computed=computed, skipped=skipped, failed=failed,
                       elapsed_s=time.perf_counter() - started)
