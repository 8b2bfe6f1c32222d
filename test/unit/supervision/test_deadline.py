"""The control thread's schedule: absolute deadlines, overruns counted and skipped, no drift."""

import threading

import pytest

from shape_compliance.supervision.deadline import DeadlineLoop, DeadlineSchedule

MS = 1_000_000


def test_deadlines_stay_on_the_grid_when_ticks_end_early():
    schedule = DeadlineSchedule(MS, 5 * MS)
    deadlines = []
    for k in range(100):
        deadlines.append(schedule.next_ns)
        # Ticks that end anywhere before the next deadline do not move the grid.
        assert schedule.done(schedule.next_ns + (k * 37_000) % (MS - 1)) == 0
    assert deadlines == [5 * MS + k * MS for k in range(100)]
    assert schedule.overruns == schedule.skipped == 0 and schedule.ticks == 100


def test_an_overrun_is_counted_and_skips_to_the_next_deadline_ahead():
    schedule = DeadlineSchedule(MS, 0)
    schedule.done(100)                       # tick 0, on time
    assert schedule.next_ns == MS
    assert schedule.done(3_500_000) == 2        # tick 1 ran to 3.5 ms: deadlines 2 and 3 lost
    assert schedule.next_ns == 4 * MS           # on the grid, not 3.5 ms + 1 ms
    assert schedule.done(6 * MS) == 1           # ran past 5 ms; 6 ms can still start on time
    assert schedule.next_ns == 6 * MS
    assert schedule.done(6 * MS + 1) == 0       # an end before the next deadline is on time
    assert (schedule.ticks, schedule.overruns, schedule.skipped) == (4, 2, 3)


def test_a_schedule_needs_a_positive_period():
    with pytest.raises(ValueError, match='period'):
        DeadlineSchedule(0, 0)
    with pytest.raises(ValueError, match='spin'):
        DeadlineLoop(0.001, lambda: None, spin_s=0.001)


def run_loop(ticks, **kwargs):
    """Run a DeadlineLoop at 1 kHz until `ticks` ticks happened; return it and the calls."""
    calls = []
    enough = threading.Event()

    def tick():
        calls.append(threading.current_thread().name)
        if len(calls) >= ticks:
            enough.set()

    loop = DeadlineLoop(0.001, tick, name='control-test', **kwargs)
    loop.start()
    assert enough.wait(60.0), f'only {len(calls)} ticks'
    loop.stop()
    assert not loop.running
    return loop, calls


@pytest.mark.parametrize('spin_s', [0.0, 0.0002])
def test_the_loop_ticks_on_its_own_thread_and_stops(spin_s):
    started = []
    loop, calls = run_loop(20, spin_s=spin_s,
                           on_start=lambda: started.append(threading.current_thread().name))
    assert started == ['control-test'] and set(calls) == {'control-test'}
    count = len(calls)
    threading.Event().wait(0.01)
    assert len(calls) == count                  # nothing after stop()
    assert loop.schedule.ticks == count and loop.error is None


def test_a_failing_tick_ends_the_loop_and_is_reported():
    errors = []

    def tick():
        raise RuntimeError('boom')

    loop = DeadlineLoop(0.001, tick, on_error=errors.append)
    loop.start()
    loop._thread.join(5.0)
    assert not loop.running
    assert [str(e) for e in errors] == ['boom'] and str(loop.error) == 'boom'
    loop.stop()                                 # harmless after the loop ended
