"""Where run.mcap's clock starts (outputs.mcap_epoch): the log's times are simulation time plus this epoch."""

import datetime

CLOCK_METADATA = "ts_drake.clock"  # run.mcap's metadata record of where its clock starts (epoch_ns)
UNIX_EPOCH = datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc)


def epoch_nanoseconds(epoch):
    """The log's clock at simulation time 0, in nanoseconds since the Unix epoch: 0 for "", else the ISO 8601
    date and time `epoch` with its zone (e.g. 2026-12-25T09:00:00Z). ValueError for any other text."""
    if not epoch:
        return 0
    when = datetime.datetime.fromisoformat(epoch)
    if when.tzinfo is None:
        raise ValueError(f"{epoch} has no time zone")
    # In integer microseconds (datetime's resolution): float seconds since 1970 would lose the nanoseconds.
    return (when - UNIX_EPOCH) // datetime.timedelta(microseconds=1) * 1000
