"""Start a run's node by forking the launcher instead of exec'ing its console script.

Five node interpreters each importing rclpy, numpy and the suite took 1.2-1.3 s of a run's start
on two cores (docs/performance.md). With ``--spawn fork`` the launcher imports each console
script's ``main`` once (:func:`preload`), then forks one child per node (:func:`spawn`). The child
is what the exec'd script would be: its own session, its log on fds 1 and 2, ``/dev/null`` on 0,
no other inherited descriptor (the launcher's lock files stay the launcher's), default signal
handlers, the run's environment, ``sys.argv`` as the script gets it, ``comm`` set to the script's
name (``ps -o comm``, ``top``), unbuffered stdio as with ``PYTHONUNBUFFERED=1``; it calls the
script's ``main`` as ``sys.exit(main())`` does and ends with ``os._exit``, never returning
into the launcher. Its exit code comes back through ``waitpid`` (:class:`Forked`). A process
run under a ``--prefix`` command (``ip netns exec ...``) is never forked: the prefix has to be
what runs, so the launcher execs it (:func:`.orchestrate.launch_specs`).

Fork safety: the launcher forks with one Python thread and before any ``rclpy.init``. Loading
rclpy starts two native LTTng-UST listener threads (its tracepoints); they are parked around
the fork by LTTng-UST's own hooks (``ust_before_fork`` and after, what ``liblttng-ust-fork``
does), which also give the child fresh listeners, as an exec'd node has. OpenBLAS (numpy)
shuts its pool down in a ``pthread_atfork`` handler and restarts it on demand.

No rclpy here at module level: the nodes' modules are imported by :func:`preload` only.
"""
from __future__ import annotations

import atexit
import ctypes
import gc
import importlib
import io
import os
import re
import signal
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path
from typing import Any, Callable, Mapping, NoReturn, Sequence

__all__ = ['ForkError', 'Forked', 'console_main', 'preload', 'spawn', 'warm']

_INTERFACE = re.compile(r'\w+\.(?:msg|srv|action)\._\w+')
_SCRIPT = re.compile(r'^from ([\w.]+) import (\w+)\n', re.MULTILINE)


class ForkError(RuntimeError):
    """The launcher cannot fork safely (it has a second Python thread)."""


class Forked:
    """A forked child, with the operations of :class:`subprocess.Popen` a launcher uses."""

    def __init__(self, pid: int, args: Sequence[str]) -> None:
        self.pid = pid
        self.args = list(args)
        self.returncode: int | None = None

    def poll(self) -> int | None:
        """The exit code (negative: killed by that signal) once it ended, else None."""
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid == self.pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the end (raises :class:`subprocess.TimeoutExpired` after ``timeout`` s)."""
        if timeout is None:
            while self.returncode is None:
                pid, status = os.waitpid(self.pid, 0)
                if pid == self.pid:
                    self.returncode = os.waitstatus_to_exitcode(status)
            return self.returncode
        end = time.monotonic() + timeout
        while self.poll() is None:
            if time.monotonic() >= end:
                raise subprocess.TimeoutExpired(self.args, timeout)
            time.sleep(0.005)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:  # never a pid that was reaped and may be reused
            os.kill(self.pid, sig)

    def terminate(self) -> None:
        self.send_signal(signal.SIGTERM)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


def console_main(script: str) -> str | None:
    """``module:function`` that the console script ``script`` (a pip-generated one, run by this
    Python) calls as ``sys.exit(main())``; None for any other program, which is exec'd."""
    try:
        text = Path(script).read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError):
        return None
    first = text.split('\n', 1)[0]
    m = _SCRIPT.search(text)
    if first != f'#!{sys.executable}' or m is None or f'sys.exit({m.group(2)}())' not in text:
        return None
    return f'{m.group(1)}:{m.group(2)}'


def preload(entry: str) -> Callable[[], Any]:
    """Import ``module:function`` (:func:`console_main`) into the launcher; the function."""
    module, name = entry.split(':')
    return getattr(importlib.import_module(module), name)


def warm() -> int:
    """Do here, once, what each node did first while it was built and needs no DDS: load the type
    support of every message and service type loaded (rclpy loads it at the first publisher of
    a type, with ``rosidl_generator_py`` and its parser: 45 ms a node) and fill ``inspect``'s
    index of the loaded modules (rclpy's logger maps every module at a node's first log line:
    35 ms). Together 0.09 s of CPU per node, 0.05 s here. How many types it loaded (each
    only once: a second call does only what is new)."""
    import inspect
    count = 0
    for name, module in list(sys.modules.items()):
        if module is None or not _INTERFACE.fullmatch(name):
            continue
        for obj in list(vars(module).values()):
            load = getattr(type(obj), '__import_type_support__', None)
            if isinstance(obj, type) and load is not None and getattr(obj, '_TYPE_SUPPORT', 0) is None:
                load()
                count += 1
    inspect.getmodule(warm, __file__)
    return count


def spawn(argv: Sequence[str], main: Callable[[], Any], env: Mapping[str, str], log_fd: int,
          cpus: Sequence[int] | None = None) -> Forked:
    """Fork a child that runs ``main`` as the console script ``argv[0]`` with ``argv[1:]``
    would, in its own session, output to ``log_fd``, environment ``env``, pinned to ``cpus``
    (None: not pinned). Raises :class:`ForkError` if this process has a second Python thread."""
    if threading.active_count() != 1:
        raise ForkError(f'cannot fork the nodes: the launcher has {threading.active_count()} threads '
                        '(use --spawn exec)')
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass
    ctypes.CDLL(None).fflush(None)  # C's stdio too: nothing buffered is written twice
    gc.collect()
    gc.freeze()  # what exists now is never collected in a child: no inherited file object
    # closes a descriptor number the child reuses, and the child's pages stay shared
    ust = _lttng_ust()
    mask = ctypes.create_string_buffer(128)  # a sigset_t
    if ust is not None:
        ust.ust_before_fork(mask)
    try:
        pid = os.fork()
    except BaseException:
        if ust is not None:
            ust.ust_after_fork_parent(mask)
        raise
    if pid == 0:
        _child(list(argv), main, dict(env), log_fd, cpus, ust, mask)
    if ust is not None:
        ust.ust_after_fork_parent(mask)
    return Forked(pid, argv)


def _child(argv: list[str], main: Callable[[], Any], env: dict[str, str], log_fd: int,
           cpus: Sequence[int] | None, ust: Any, mask: Any) -> NoReturn:
    code = 127
    keep: list[Any] = []  # the launcher's stdio objects: never finalised (they would close 0-2)
    try:
        os.setsid()
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        os.closerange(3, _max_fd())
        _default_handlers()  # before the mask is lifted: a signal pending since the fork gets them
        if ust is not None:
            ust.ust_after_fork_child(mask)  # its listener threads, afresh; the mask restored
        signal.pthread_sigmask(signal.SIG_SETMASK, set())
        os.environ.clear()
        os.environ.update(env)
        if cpus:
            os.sched_setaffinity(0, set(cpus))
        name = os.path.basename(argv[0])
        _set_comm(name)
        keep += [sys.stdin, sys.stdout, sys.stderr]
        sys.stdin = io.TextIOWrapper(io.FileIO(0, 'r', closefd=False), encoding=sys.stdin.encoding)
        sys.stdout = _unbuffered(1, sys.stdout)
        sys.stderr = _unbuffered(2, sys.stderr)
        sys.argv = [argv[0].removesuffix('.exe'), *argv[1:]]
        code = _run(main)
        atexit._run_exitfuncs()
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        ctypes.CDLL(None).fflush(None)
    except BaseException as exc:
        try:
            traceback.print_exc()
            sys.stderr.flush()
            if isinstance(exc, KeyboardInterrupt):  # a Ctrl-C before main: end of it, as CPython
                signal.signal(signal.SIGINT, signal.SIG_DFL)
                os.kill(os.getpid(), signal.SIGINT)
        except BaseException:
            pass
    finally:
        os._exit(code)


def _run(main: Callable[[], Any]) -> int:
    """``sys.exit(main())`` of a console script, as the exit code the interpreter would give."""
    try:
        return _exit_code(main())
    except SystemExit as exc:
        return _exit_code(exc.code)
    except KeyboardInterrupt:
        traceback.print_exc()
        sys.stderr.flush()
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # as CPython ends on an uncaught Ctrl-C
        os.kill(os.getpid(), signal.SIGINT)
        return 130
    except BaseException:
        sys.excepthook(*sys.exc_info())
        return 1


def _exit_code(value: object) -> int:
    if value is None:
        return 0
    if isinstance(value, int):
        return value & 0xFF
    print(value, file=sys.stderr)
    return 1


def _default_handlers() -> None:
    """Every handler as a fresh interpreter has it: SIGINT raises KeyboardInterrupt, SIGPIPE and
    SIGXFSZ ignored, the rest the system default; no wake-up fd."""
    for sig in signal.valid_signals():
        if sig in (signal.SIGKILL, signal.SIGSTOP):
            continue
        try:
            signal.signal(sig, signal.SIG_DFL)
        except (OSError, ValueError):
            pass
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGPIPE, signal.SIG_IGN)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    signal.set_wakeup_fd(-1)


def _unbuffered(fd: int, old: Any) -> io.TextIOWrapper:
    """A stream on ``fd`` as ``PYTHONUNBUFFERED=1`` makes stdout and stderr."""
    return io.TextIOWrapper(io.FileIO(fd, 'w', closefd=False), encoding=old.encoding,
                            errors=old.errors, write_through=True)


def _set_comm(name: str) -> None:
    """``/proc/self/comm`` (``ps -o comm``, ``top``): what an exec'd script gets."""
    try:
        ctypes.CDLL(None).prctl(15, name.encode()[:15], 0, 0, 0)  # PR_SET_NAME
    except (OSError, AttributeError):
        pass


def _max_fd() -> int:
    try:
        return max(int(fd) for fd in os.listdir('/proc/self/fd')) + 1
    except (OSError, ValueError):
        return os.sysconf('SC_OPEN_MAX')


def _lttng_ust() -> Any:
    """LTTng-UST as loaded with rclpy (its fork hooks), or None when it is not loaded."""
    try:
        with open('/proc/self/maps', encoding='utf-8', errors='replace') as f:
            paths = {line.split()[-1] for line in f if 'liblttng-ust-' in line and '.so' in line}
    except OSError:
        return None
    for path in sorted(paths):
        if 'tracepoint' in os.path.basename(path) or 'fork' in os.path.basename(path):
            continue
        try:
            lib = ctypes.CDLL(path)
            lib.ust_before_fork  # noqa: B018 (the 2.x hooks)
        except (OSError, AttributeError):
            continue
        for fn in (lib.ust_before_fork, lib.ust_after_fork_parent, lib.ust_after_fork_child):
            fn.argtypes, fn.restype = [ctypes.c_void_p], None
        return lib
    return None
