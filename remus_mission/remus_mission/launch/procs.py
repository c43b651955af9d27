"""Child processes of a run: how they are started, watched and stopped.

Each node is its own OS process in its own process group (a new session), with the full
environment (the ROS wheels' ``LD_LIBRARY_PATH`` and ``_ROS_WHEELS_BOOTSTRAP_COMPLETE`` kept),
``ROS_DOMAIN_ID`` set and discovery limited to localhost (or the subnet, for a run across hosts:
docs/two-hosts.md); stdout and stderr go to the node's log
file in the run folder. A child is its command exec'd, or a fork of the launcher that calls the
console script's ``main`` (:mod:`.fork`); both are watched through one :class:`Handle`. A run's
children start unpinned and are pinned (:func:`pin`) once up. Stopping sends SIGINT to the
group, then SIGTERM, then SIGKILL, each after a deadline, and only ever to the groups this
launcher started. Before SIGKILL a child gets :data:`~remus_msgs_py.process.STACK_DUMP_SIGNAL`,
on which a remus-sim process writes its threads' Python stacks to its log: a hang at shutdown
then says where it hung.
"""
from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Callable, Literal, Mapping, Protocol, Sequence

from remus_msgs_py.process import STACK_DUMP_SIGNAL

from .fork import spawn

__all__ = ['Child', 'DiscoveryRange', 'EventLog', 'Handle', 'ProcessSpec', 'child_env', 'is_stopped',
           'last_error', 'pin', 'signal_child', 'start', 'stop_all', 'tail']

DiscoveryRange = Literal['LOCALHOST', 'SUBNET']
"""The ``ROS_AUTOMATIC_DISCOVERY_RANGE`` a run's children get."""


@dataclass(frozen=True)
class ProcessSpec:
    """One process of a run: ``name`` (log file ``<name>.log``), its argv and extra env.

    ``participant`` is the lockstep ack name it answers with (the dynamics waits for it), or
    None; ``lag`` > 0 lets that participant fall up to ``lag`` steps behind (a recorder; see
    :mod:`remus_msgs_py.lockstep`). ``required`` processes end the run when they exit; the
    recorder and user extras can set it to taste. ``stop_first`` processes are stopped, and
    waited for, before the others: a lagging recorder drains its queues while every publisher
    is still there. An ``observer`` answers nothing (a live viewer's bridge): like a lagging
    recorder it is pinned off the ring's CPUs, where it would otherwise take the ring's time.
    """

    name: str
    argv: tuple[str, ...]
    env: Mapping[str, str] = field(default_factory=dict)
    participant: str | None = None
    required: bool = True
    lag: int = 0
    stop_first: bool = False
    observer: bool = False


class Handle(Protocol):
    """What a launcher does with a started process: a :class:`subprocess.Popen` (exec'd) or a
    :class:`.fork.Forked` (forked)."""

    pid: int
    returncode: int | None

    def poll(self) -> int | None: ...

    def wait(self, timeout: float | None = None) -> int: ...

    def send_signal(self, sig: int) -> None: ...


@dataclass
class Child:
    """A started process and its log. ``popen`` is its :class:`Handle` (the name is older than
    forked children)."""

    spec: ProcessSpec
    popen: Handle
    log_path: Path
    log: IO[bytes]
    hung: bool = False
    """True once SIGINT and SIGTERM, each with its deadline, did not stop it."""
    started_at: float = field(default_factory=time.monotonic)
    pinned: bool = False
    """True once :func:`pin` pinned it."""
    log_start: int = 0
    """Size of the log when the child started (a reused run folder appends)."""

    def has_written(self) -> bool:
        """True once the child wrote to its log (a remus-sim node: once it is built)."""
        try:
            return self.log_path.stat().st_size > self.log_start
        except OSError:
            return False

    @property
    def name(self) -> str:
        return self.spec.name

    def returncode(self) -> int | None:
        return self.popen.poll()


class EventLog:
    """``launcher.log`` in the run folder: one line per launcher event (a child started, pinned,
    signalled, exited), in the nodes' log format (``[INFO] [<epoch s>] [launcher]: ...``), so
    ``bench/bench_startup.py`` can put every process's events on one time line."""

    def __init__(self, path: Path | None) -> None:
        self._file = open(path, 'a', encoding='utf-8') if path is not None else None

    def __call__(self, message: str) -> None:
        if self._file is not None:
            self._file.write(f'[INFO] [{time.time():.6f}] [launcher]: {message}\n')
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def child_env(domain_id: int, base: Mapping[str, str] | None = None, *,
              discovery_range: DiscoveryRange = 'LOCALHOST') -> dict[str, str]:
    """The environment every child gets: ours (library paths, ``ROS_STATIC_PEERS``,
    ``FASTDDS_BUILTIN_TRANSPORTS`` included) plus isolation: the run's domain, discovery limited
    to ``discovery_range`` (``SUBNET`` for nodes on other hosts)."""
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = discovery_range
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def start(spec: ProcessSpec, env: Mapping[str, str], log_dir: Path,
          cpus: Sequence[int] | None = None, main: Callable[[], Any] | None = None) -> Child:
    """Start ``spec`` in its own session with output to ``log_dir/<name>.log``.

    ``cpus`` pins the child (and what it execs) to those CPUs from the start (a launcher of
    several children rather :func:`pin` s each once it is up). With ``main``, the console
    script ``spec.argv[0]``'s main (:func:`.fork.preload`), the child is forked from this
    process and calls it (:func:`.fork.spawn`) instead of exec'ing the script.
    """
    log_path = log_dir / f'{spec.name}.log'
    log = open(log_path, 'ab')
    start_size = os.fstat(log.fileno()).st_size
    full_env = {**env, **spec.env}
    if main is not None:
        forked = spawn(spec.argv, main, full_env, log.fileno(), cpus)
        return Child(spec, forked, log_path, log, pinned=bool(cpus), log_start=start_size)

    def pin_self() -> None:
        if cpus:
            os.sched_setaffinity(0, set(cpus))

    popen = subprocess.Popen(list(spec.argv), stdin=subprocess.DEVNULL, stdout=log,
                             stderr=subprocess.STDOUT, env=full_env, start_new_session=True,
                             preexec_fn=pin_self if cpus else None)
    return Child(spec, popen, log_path, log, pinned=bool(cpus), log_start=start_size)


def pin(child: Child, cpus: Sequence[int]) -> int:
    """Pin every thread of every process in ``child``'s session to ``cpus``; how many threads.

    For a child that is up: a launcher starts its children unpinned, so that on a machine with
    more than one CPU their imports run in parallel (a lockstep run's nodes share one CPU, and
    their start-up on it took longer than the run of a short scenario), and pins each once it has
    its threads. Threads created later inherit the mask of the thread creating them. A thread
    or process that ends meanwhile is skipped; the listing is repeated until it finds nothing new.
    """
    done: set[int] = set()
    wanted = set(cpus)
    while True:
        tids: set[int] = set()
        for pid in _session(child.popen.pid):
            try:
                tids.update(int(t) for t in os.listdir(f'/proc/{pid}/task'))
            except OSError:
                continue
        new = tids - done
        if not new:
            break
        for tid in new:
            try:
                os.sched_setaffinity(tid, wanted)
            except OSError:  # ended meanwhile (or not ours to pin)
                pass
        done |= new
    child.pinned = True
    return len(done)


def _session(sid: int) -> list[int]:
    """The processes of session ``sid`` (the child that leads it first)."""
    out = [sid]
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == sid:
            continue
        try:
            with open(f'/proc/{entry}/stat', 'rb') as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat[stat.rindex(b')') + 2:].split()
        if len(fields) > 3 and int(fields[3]) == sid:  # field 6, session
            out.append(int(entry))
    return out


def _signal_group(child: Child, sig: signal.Signals) -> None:
    if child.popen.poll() is not None:
        return
    try:
        os.killpg(child.popen.pid, sig)  # the group this launcher created for the child
    except ProcessLookupError:
        pass


def signal_child(child: Child, sig: signal.Signals) -> None:
    """Send ``sig`` to ``child``'s process group (a fault: SIGKILL, SIGSTOP, SIGCONT); nothing
    if it has exited."""
    _signal_group(child, sig)


def is_stopped(child: Child) -> bool:
    """Whether ``child``'s main process is stopped (SIGSTOP: state T in /proc), so it answers
    nothing while alive and in the graph."""
    try:
        with open(f'/proc/{child.popen.pid}/stat', 'rb') as f:
            stat = f.read()
    except OSError:
        return False
    return stat[stat.rindex(b')') + 2:][:1] in (b'T', b't')


def stop_all(children: Sequence[Child], *, int_deadline: float = 5.0, term_deadline: float = 3.0,
             log: Callable[[str], None] = lambda _: None) -> None:
    """Stop the ``stop_first`` children, then the rest; returns when every child is reaped.

    Each group: SIGINT every child's process group; SIGTERM what is left after
    ``int_deadline`` s; then SIGKILL. Groups are signalled again at each stage, so a grandchild
    that outlived its parent is not left behind.
    """
    first = [ch for ch in children if ch.spec.stop_first]
    _stop_group(first, int_deadline, term_deadline, log)
    _stop_group([ch for ch in children if not ch.spec.stop_first], int_deadline, term_deadline, log)


def _stop_group(children: Sequence[Child], int_deadline: float, term_deadline: float,
                log: Callable[[str], None]) -> None:
    for sig, deadline in ((signal.SIGINT, int_deadline), (signal.SIGTERM, term_deadline),
                          (signal.SIGKILL, 5.0)):
        live = [ch for ch in children if ch.popen.poll() is None]
        if not live:
            break
        if sig == signal.SIGKILL:
            for ch in live:
                ch.hung = True
            _dump_stacks(live)
        log(f'{sig.name} to {", ".join(ch.name for ch in live)}')
        for ch in live:
            _signal_group(ch, sig)
        _wait(live, deadline, log)
    for ch in children:
        try:
            os.killpg(ch.popen.pid, signal.SIGKILL)  # leftovers in the child's own group, if any
        except (ProcessLookupError, PermissionError):
            pass
        ch.popen.wait()
        ch.log.close()


def _wait(children: Sequence[Child], deadline: float,
          log: Callable[[str], None] = lambda _: None) -> None:
    end = time.monotonic() + deadline
    live = [ch for ch in children if ch.popen.poll() is None]
    while live and time.monotonic() < end:
        time.sleep(0.005)  # the command waits on the last exit: poll it finely
        for ch in [ch for ch in live if ch.popen.poll() is not None]:
            live.remove(ch)
            log(f'{ch.name} exited with code {ch.popen.returncode}')


STACK_DUMP_WAIT = 1.0
"""Seconds given to a child to write its stacks to its log before SIGKILL."""


def _dump_stacks(children: Sequence[Child]) -> None:
    """Ask each child (its main process only) for a stack dump into its log, and wait for it."""
    for ch in children:
        try:
            os.kill(ch.popen.pid, STACK_DUMP_SIGNAL)
        except ProcessLookupError:
            pass
    _wait(children, STACK_DUMP_WAIT)  # a process without the handler dies of the signal: as good


def last_error(child: Child) -> str:
    """The message of the last ``[ERROR]`` line ``child`` wrote to its log in this run (a
    remus-sim node's reason for a non-zero exit), or ''."""
    try:
        with open(child.log_path, 'rb') as f:
            f.seek(child.log_start)
            text = f.read().decode('utf-8', errors='replace')
    except OSError:
        return ''
    lines = [ln for ln in text.splitlines() if '[ERROR]' in ln]
    if not lines:
        return ''
    head, sep, message = lines[-1].partition(']: ')
    return message.strip() if sep else lines[-1].strip()


def tail(path: Path, lines: int = 20) -> str:
    """The last ``lines`` lines of a log file (empty if it does not exist)."""
    try:
        text = path.read_text(encoding='utf-8', errors='replace')
    except OSError:
        return ''
    return '\n'.join(text.splitlines()[-lines:])
