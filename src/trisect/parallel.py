"""Independent tasks (the points of a sweep, the designs of a synthesis run, the placer seeds
of an FPGA run), run in order on this process or as Ray tasks.

* serial (the default): no Ray import, each task in turn.
* Ray (`--ray`: a local Ray on this machine; `--address HOST:PORT`: join a running cluster,
  whose nodes must have the same trisect installed and, for hardware flows, the same
  checkout path and tools): every task submitted at once, a progress bar over finished tasks.

Either way the results come back in task order, and a task that fails is reported with its
error while the others run on, so one bad point does not lose a sweep. The functions given
must be module-level (Ray pickles them by reference) and their results plain data.
"""
from __future__ import annotations

import atexit
import socket
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from trisect.errors import UserError

POLL_S = 0.25  # how often the driver looks for finished Ray tasks (and for Ctrl-C)
PROBE_S = 5.0  # how long a cluster head may take to accept a TCP connection


@dataclass(frozen=True)
class Backend:
    """Where tasks run: address None and ray False = serial; ray True = a local Ray unless
    `address` names a cluster."""
    ray: bool = False
    address: str | None = None

    @property
    def name(self) -> str:
        return "serial" if not self.ray else f"ray ({self.address or 'local'})"


SERIAL = Backend()


def backend(ray: bool, address: str | None) -> Backend:
    """The backend of --ray / --address (an address implies Ray)."""
    if address is not None:
        host, _, port = address.rpartition(":")
        if not host or not (port.isascii() and port.isdigit()) or not 0 < int(port) < 65536:
            raise UserError(f"--address {address!r}: expected HOST:PORT of a running Ray cluster's head "
                            "(e.g. 10.0.0.5:6379)")
    return Backend(ray or address is not None, address)


@dataclass
class Outcome:
    label: str
    value: Any = None
    error: str | None = None  # one line (the task's exception), None when it succeeded

    @property
    def ok(self) -> bool:
        return self.error is None


def _error_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0] if isinstance(exc, UserError) else f"{type(exc).__name__}: {text}"


def run_tasks(fn: Callable[[Any], Any], items: Sequence[Any], labels: Sequence[str], be: Backend,
              *, on_done: Callable[[Outcome], None] | None = None, progress: bool = True) -> list[Outcome]:
    """fn(item) for every item; the outcomes in item order. `on_done` sees each outcome as it
    finishes (serially: in order). KeyboardInterrupt stops everything (Ray tasks cancelled)."""
    if not be.ray:
        out = []
        for it, label in zip(items, labels):
            try:
                o = Outcome(label, fn(it))
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:  # noqa: BLE001 - reported with the task, the others run on
                o = Outcome(label, error=_error_line(exc))
            out.append(o)
            if on_done:
                on_done(o)
        return out
    return _run_ray(fn, items, labels, be, on_done, progress)


def _apply(fn, item):
    return fn(item)


def _probe(address: str, timeout_s: float = PROBE_S) -> None:
    """A TCP connection to a cluster's head, so that an unreachable address is one clear error
    (ray.init retries it for minutes)."""
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise UserError(f"--address {address}: no Ray cluster head answers there ({exc.strerror or exc}); "
                        "start one with `ray start --head` or check the address") from None


def _run_ray(fn, items, labels, be: Backend, on_done, progress: bool) -> list[Outcome]:
    try:
        import ray
    except ImportError:
        raise UserError("--ray / --address need Ray: pip install 'trisect[cluster]' (or pip install ray)") from None
    from tqdm import tqdm

    if not ray.is_initialized():  # once per process: the next run_tasks reuses it
        if be.address:
            _probe(be.address)
        try:
            ray.init(address=be.address, include_dashboard=False, log_to_driver=True,
                     configure_logging=False)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise UserError(f"cannot start or join Ray ({be.name}): {str(exc).splitlines()[0]}") from None
        atexit.register(ray.shutdown)  # stops the local Ray this process started; leaves a cluster running
    remote = ray.remote(max_retries=0)(_apply)  # a function, whatever callable fn is
    fn_ref = ray.put(fn)
    refs = [remote.remote(fn_ref, it) for it in items]
    where = {ref: i for i, ref in enumerate(refs)}
    outcomes: list[Outcome | None] = [None] * len(refs)
    bar = tqdm(total=len(refs), desc=f"tasks on {be.name}", unit="task", disable=not progress,
               file=sys.stderr, leave=False)
    pending = list(refs)
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=POLL_S)
            for ref in done:
                i = where[ref]
                try:
                    o = Outcome(labels[i], ray.get(ref))
                except ray.exceptions.RayTaskError as exc:
                    cause = exc.cause if getattr(exc, "cause", None) is not None else exc
                    o = Outcome(labels[i], error=_error_line(cause))
                except ray.exceptions.RayError as exc:  # a worker or node died
                    o = Outcome(labels[i], error=f"{type(exc).__name__}: {str(exc).splitlines()[0]}")
                outcomes[i] = o
                bar.update(1)
                if on_done:
                    on_done(o)
    except KeyboardInterrupt:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        bar.close()
    return [o for o in outcomes if o is not None]


def failures(outcomes: Sequence[Outcome]) -> list[str]:
    """'label: error' of every failed task."""
    return [f"{o.label}: {o.error}" for o in outcomes if not o.ok]
