"""The batch's records spooled to disk: the sorted output, no record lost or doubled, flat client memory.

The truths are the pre-spool semantics, written out plainly: this run's
records in input order, then the kept records of other parts in the order they
had, the last record of a key winning at the key's first place; and
:func:`~feeder_opt.batch.find_part_files`' own sort for the file order.
"""

from __future__ import annotations

import gc
import json
import os
import threading
import time
import tracemalloc

import pytest
from conftest import MODELS
from hypothesis import given, settings
from hypothesis import strategies as st

from feeder_opt.batch import BatchRun, find_part_files, run_batch, summary_lines
from feeder_opt.batch.alarm import thread_alarm
from feeder_opt.batch.jobs import BatchJob, BatchSettings
from feeder_opt.batch.output import _Entry, _Output
from feeder_opt.batch.pool import _execute, walk_part_files
from feeder_opt.batch.spool import Spool
from feeder_opt.search import FeederModel

EXITS = ("band", "fence")


def entry(source: str, exit: str, tag: str, size: int = 0) -> _Entry:
    line = json.dumps({"source": source, "exit": exit, "tag": tag, "pad": "x" * size}) + "\n"
    return _Entry(source, exit, "ok", 1, 0.1, line, {"name": source})


@settings(max_examples=60, deadline=None)
@given(n_parts=st.integers(0, 6),
       kept=st.lists(st.tuples(st.sampled_from("abcdefgh"), st.sampled_from(EXITS), st.integers(0, 9)), max_size=12),
       arrivals=st.permutations(range(12)), k_new=st.integers(0, 12), every=st.sampled_from([0.0, 3600.0]))
def test_the_output_is_the_sorted_union_with_each_record_once(tmp_path_factory, n_parts, kept, arrivals, k_new,
                                                              every):
    mine = [(f"p{i}", e) for i in range(n_parts) for e in EXITS]
    kept = [((f"p{ord(c) % 4}" if c < "e" else c), e, t) for c, e, t in kept]  # some of mine, some others
    want = {k: None for k in mine}  # the old output's dict: first place wins, last value wins
    for s, e, t in kept:
        want[(s, e)] = f"kept{t}"
    spool = Spool()
    spool.add_keys(mine)
    for s, e, t in kept:
        spool.add_keys([(s, e)])
        spool.add(spool.position(s, e), s, e, ("ok", "error")[t % 2], 1 + t % 3, 0.1 * t, entry(s, e, f"kept{t}").line,
                  {})
    out = tmp_path_factory.mktemp("spool") / "out.jsonl"
    output = _Output(spool, len(mine), str(out), "jsonl", None, every)
    new = [p for p in arrivals if p < len(mine)][:k_new]
    for pos in new:  # results arrive in any order; each replaces what was kept at its place
        want[mine[pos]] = "new"
        output.add(pos, entry(*mine[pos], "new"))
    output.write()
    got = [json.loads(line) for line in out.read_text().splitlines()]
    assert [(r["source"], r["exit"], r["tag"]) for r in got] == [(*k, t) for k, t in want.items() if t is not None]
    assert [e.source for e in spool.entries(len(mine))] == [s for (s, _), t in want.items() if t and s.startswith("p")
                                                            and int(s[1:]) < n_parts]
    spooled = BatchRun(spool.entries(len(mine)), exits=EXITS)
    listed = BatchRun(list(spooled.entries), exits=EXITS)  # the plain list's counting is the truth
    assert (spooled.counts, spooled.parts, summary_lines(spooled)) == (listed.counts, listed.parts,
                                                                        summary_lines(listed))
    spool.close()


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.sampled_from(["a", "b", "a-b", "a b", "é", "z", "A", "a.b", "Ω", "0"]),
                         min_size=1, max_size=3), min_size=1, max_size=15))
def test_spooled_files_come_in_find_part_files_order(tmp_path_factory, names):
    root = tmp_path_factory.mktemp("files")
    for parts in names:
        path = root.joinpath(*parts[:-1], parts[-1] + ".json")
        if any(p.is_file() for p in [path, *path.parents]) or path.is_dir():
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("{}")
    paths = [str(root), str(root)]  # twice: each file once
    spool = Spool()
    assert spool.add_files(walk_part_files(paths)) == len(find_part_files(paths))
    assert list(spool.files()) == find_part_files(paths)
    spool.close()


def test_client_memory_is_flat_while_records_stream_to_the_file(tmp_path):
    """10 000 records of 3 KB (30 MB) pass through the output; the Python heap stays under 8 MiB.

    (About 3 MiB: the 1 MiB pieces the file is written in; SQLite's own page
    cache, 2 MB by default, is not Python's heap.)
    """
    n, out = 10_000, tmp_path / "big.jsonl"
    spool = Spool()
    spool.add_keys((f"p{i:05d}", "band") for i in range(n))
    output = _Output(spool, n, str(out), "jsonl", None, 0.5)
    order = [*range(1, n, 2), *range(0, n, 2)]  # odd places first: the file is sorted all the same
    tracemalloc.start()
    try:
        for pos in order:
            output.add(pos, entry(f"p{pos:05d}", "band", "new", 3000))
        output.write()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 * 2**20, f"heap peak {peak / 2**20:.1f} MiB"
    with open(out) as fh:
        sources = [json.loads(line)["source"] for line in fh]
    assert sources == [f"p{i:05d}" for i in range(n)]
    spool.close()


def test_the_spool_is_removed_with_the_run_and_on_errors(tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    os.mkdir(tmp_path / "tmp")
    run = run_batch([MODELS / "square.json"], out=str(tmp_path / "o.jsonl"), workers=1)
    def spools():
        return [n for n in os.listdir(tmp_path / "tmp") if n.startswith("feeder-opt-spool-")]

    assert [e.status for e in run.entries] == ["ok"] and spools() == []  # open for the summary, but unlinked
    del run
    gc.collect()
    assert spools() == []
    (tmp_path / "bad.jsonl").write_text("not a record\n")
    with pytest.raises(Exception, match="is not a feeder-opt batch record"):
        run_batch([MODELS / "square.json"], out=str(tmp_path / "bad.jsonl"), resume=True, workers=1)
    gc.collect()
    assert spools() == []


def test_the_local_pool_takes_jobs_as_it_needs_them():
    jobs = [BatchJob(i, str(MODELS / f"{n}.json"), "band") for i, n in enumerate(["square", "triangle", "pentagon",
                                                                             "gear", "t-part", "square"])]
    consumed, seen = [], []

    def lazily():
        for job in jobs:
            consumed.append(job)
            yield job

    for res in _execute(lazily(), BatchSettings(FeederModel()), 1):
        seen.append(res.index)
        assert len(consumed) - len(seen) <= 2  # twice the workers in flight, no list of every job
    assert sorted(seen) == list(range(6))


class Late(BaseException):
    pass


def test_a_thread_alarm_stops_a_loop_in_its_thread_only_and_never_fires_late():
    hit = {}

    def spin():
        t0 = time.perf_counter()
        try:
            with thread_alarm(0.2, Late):
                while True:
                    pass
        except Late:
            hit["after"] = time.perf_counter() - t0

    other = threading.Thread(target=spin)
    other.start()
    other.join(10)
    assert 0.2 <= hit["after"] < 0.2 * 1.1 + 0.5
    for k in range(300):  # blocks that end about when their alarm fires: nothing may be raised after the block
        try:
            with thread_alarm(1e-4, Late):
                t0 = time.perf_counter()
                while time.perf_counter() - t0 < 1e-4 * (k % 3):
                    pass
        except Late:
            pass
        time.sleep(0)
        sum(range(100))  # bytecodes after the block: a leaked exception would be raised here


def test_output_clash_streams_the_inputs_and_still_finds_a_link(tmp_path):
    from feeder_opt.io.atomic import output_clash

    part = tmp_path / "part.json"
    part.write_text("{}")
    os.link(part, tmp_path / "hard.jsonl")
    taken = []

    def inputs(n):
        for i in range(n):
            taken.append(i)
            yield str(tmp_path / f"missing-{i}.json") if i != n - 2 else str(part)

    assert output_clash({"--out": str(tmp_path / "new.jsonl")}, inputs(10_000)) is None
    assert taken == []  # an output that does not exist yet clashes with nothing: no input is even looked at
    assert output_clash({"--out": str(tmp_path / "hard.jsonl")}, inputs(10)) == ("--out", str(part))
