"""The cyclic garbage collector in roadload's own processes, and around a fork.

A process that writes reports holds matplotlib, WeasyPrint, pandas and the
fonts they load for as long as it lives, and every full collection walked all of
it: building the five paper scenarios' PDFs triggered 19 of them, 3.0 of 26 CPU
seconds (measured with ``gc.callbacks``). :func:`settle` takes what is alive
(once the exporters are imported) out of the collector's passes and makes the
youngest passes rarer; :func:`frozen_while_forking` keeps a forked worker from
touching, and so copying, every page it inherits.
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator

GC_THRESHOLD = (2000, 10, 10)
"""The collector's thresholds in a settled process: a young pass every 2,000 allocations
net (Python's default: 700), the older ones as by default."""
_settled = False


def settle() -> bool:
    """Collect, then freeze what is alive (:func:`gc.freeze`) and set :data:`GC_THRESHOLD`,
    once per process; whether this call did it.

    For a process roadload owns (the CLI's, a pool's worker), not a library's
    caller: what is frozen is never collected again, which is right for modules,
    fonts and caches that live as long as the process. What the reports then build
    and drop is collected as before, in fewer passes (for the five paper PDFs
    2,400 -> 800, of them 19 -> 6 full): the collector's time drops from 3.0 to
    1.6-1.9 s and the peak memory grows by 7 MiB (254 -> 261 MiB). A second call
    does nothing: it would freeze for good what is alive then, a report's objects
    among them.
    """
    global _settled
    if _settled:
        return False
    gc.collect()
    gc.freeze()
    gc.set_threshold(*GC_THRESHOLD)
    _settled = True
    return True


@contextlib.contextmanager
def frozen_while_forking() -> Iterator[None]:
    """While the body forks workers, what this process holds is frozen: their collections
    then skip what they inherit instead of touching (and so copying) every page of it.

    In a process that is frozen already (settled, or by its owner) the freeze is left
    as it is: unfreezing after the body would undo the owner's, and freezing more
    would keep this call's objects from ever being collected.
    """
    if gc.get_freeze_count():
        yield
        return
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
