"""Work shared among a process and its forked children: each piece is claimed once."""

from __future__ import annotations

import os

import pytest

from hexiso.infra.fork import Claims

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


@needs_fork
def test_exactly_one_of_several_forked_processes_claims_a_piece() -> None:
    claims = Claims()
    children = []
    for _ in range(4):
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child
            os.close(read)
            os.write(write, b"1" if claims.take("figure-a") else b"0")
            os._exit(0)
        os.close(write)
        children.append((pid, read))
    mine = claims.take("figure-a")
    got = [mine]
    for pid, read in children:
        got.append(os.read(read, 1) == b"1")
        os.close(read)
        os.waitpid(pid, 0)
    assert sum(got) == 1
    # another piece is free; a piece claimed once stays claimed
    assert claims.take("figure-b") and not claims.take("figure-b")
    folder = claims.folder
    claims.close()
    assert not folder.exists()
    assert not claims.take("figure-c")  # the parent has finished: nothing to claim
