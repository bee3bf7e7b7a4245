"""How a ts-drake command ends: the exit statuses, and the signals that end it with its results intact.

    0    done: a run that reached the end of its trajectory; a bench whose trials all ran
    1    a bench with trials that crashed or were interrupted (their records say why; --resume reruns them)
    2    bad input: a one-line error; nothing was run, written or changed
    3    a run that completed as FAILED (its outputs are written; a bench records it as a result)
    4    an internal error: a bug in ts_drake, with its traceback
    128 + N  ended by signal N: 129 SIGHUP, 130 SIGINT (Ctrl-C), 143 SIGTERM; earlier results are left as they
         were and a bench keeps every finished trial. SIGKILL (137) cannot be caught: every file is still
         written whole or not at all.
"""

import signal
import sys

EXIT_DONE, EXIT_TRIALS_CRASHED, EXIT_USAGE, EXIT_RUN_FAILED, EXIT_INTERNAL = 0, 1, 2, 3, 4
ENDING_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
HELP = ("Exit status: 0 done; 1 a bench with crashed or interrupted trials; 2 bad input (nothing changed); "
        "3 a run that completed as FAILED; 4 an internal error (a bug); 128 + N ended by signal N (130 Ctrl-C, "
        "143 SIGTERM, 129 SIGHUP), earlier results left as they were.")


class Ended(KeyboardInterrupt):
    """The command was asked to end by `signum` (SIGINT arrives as KeyboardInterrupt itself)."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


RECEIVED = []  # the ending signals this process has received, first first


def end_on_signals():
    """Makes SIGTERM and SIGHUP end the command as Ctrl-C does (raising Ended, a KeyboardInterrupt, in the main
    thread), so that every way of stopping it unwinds through the same cleanup; each is recorded in RECEIVED,
    since one that arrives while a compiled module initialises surfaces as that module's ImportError."""
    def raise_ended(signum, frame):
        RECEIVED.append(signum)
        raise KeyboardInterrupt if signum == signal.SIGINT else Ended(signum)

    for sig in ENDING_SIGNALS:
        signal.signal(sig, raise_ended)
    sys.unraisablehook = _quiet_about_ending(sys.unraisablehook)


def _quiet_about_ending(default_hook):
    """An unraisable-exception hook that says nothing of the ending signal's own exception: raised where Python
    cannot propagate it (a weakref callback such as importlib's module-lock cleanup, a __del__), it would print
    "Exception ignored in ..." with a traceback after the one-line message. end_if_received ends the command at
    the next checkpoint instead."""
    def hook(unraisable):
        if RECEIVED and isinstance(unraisable.exc_value, KeyboardInterrupt):
            return
        default_hook(unraisable)

    return hook


def end_if_received():
    """Ends the command now (raises as the signal's handler does) if an ending signal arrived and its exception
    was swallowed on the way: a library that imports an optional compiled module under `except ImportError`
    takes a signal raised inside that import for a missing module, and carries on. Called where the command
    would otherwise go on to run or write."""
    if RECEIVED:
        raise KeyboardInterrupt if RECEIVED[0] == signal.SIGINT else Ended(RECEIVED[0])


def ending_signal(error):
    """The signal that ended the command with `error` (an Ended, a KeyboardInterrupt, or whatever a signal
    turned into), or None."""
    if isinstance(error, Ended):
        return error.signum
    if RECEIVED:
        return RECEIVED[0]
    return signal.SIGINT if isinstance(error, KeyboardInterrupt) else None
