"""Session-wide set-up for every test directory.

SIGINT gets Python's own handler in the test process, whatever it inherited. A shell starts a
background job (``cmd &``, as CI harnesses and scripts do) with SIGINT ignored, and an ignored
signal stays ignored through every exec: the nodes and runs the tests start would then ignore
the SIGINT the launcher and the tests send them, and stop only on SIGTERM. A handled signal is
reset to its default on exec, so children start as they would from a terminal.
"""
import signal

signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_configure(config):
    config.addinivalue_line('markers', 'leaves_threads: the test leaves a thread running in the '
                            'test process (collected last: see pytest_collection_modifyitems)')


def pytest_collection_modifyitems(config, items):
    """Tests marked ``leaves_threads`` run after all others. Dask's client keeps its offload
    thread for the life of the process once used (tests/analysis/test_cluster.py), and
    tests/launch/test_fork.py forks the test process itself, which the launcher refuses while a
    second thread runs (a fork copies only the calling thread)."""
    items.sort(key=lambda item: item.get_closest_marker('leaves_threads') is not None)
