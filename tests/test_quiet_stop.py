"""A sweep's stop keeps the process pool's manager thread quiet: while the workers are
terminated, that thread tears the pool down as broken, and an exception it meets there was
printed to stderr after the command's one line (seen once in the signal-at-any-moment test:
'Exception in thread Thread-1: ... in run')."""
import threading

from exu_bicycle.sweeps.executors import _quiet_thread


def _raise():
    raise RuntimeError("broken pool")


def test_the_stopped_thread_is_quiet_and_the_others_are_not():
    seen = []
    previous = threading.excepthook
    threading.excepthook = lambda args: seen.append(args.thread.name)
    try:
        manager = threading.Thread(target=_raise, name="manager")
        other = threading.Thread(target=_raise, name="other")
        with _quiet_thread(manager):
            manager.start()
            manager.join()
            other.start()
            other.join()
        assert seen == ["other"]  # the manager's exception swallowed, the other's reported
        assert threading.excepthook is not previous  # the test's own hook is back
        late = threading.Thread(target=_raise, name="late")
        late.start()
        late.join()
        assert seen == ["other", "late"]
    finally:
        threading.excepthook = previous
