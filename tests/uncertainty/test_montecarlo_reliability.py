"""hexiso montecarlo against hostile input: every refusal is one line, exit 2, no traceback,
no warning, nothing written or changed; valid runs keep their numbers; a resume checks its
chunks.

The numbers of valid runs are compared with ``data/montecarlo_before.json``: the --json of
the two specs below written by the command before its input checks were added (floats to
1e-12, the timings aside).

The standard error is read at the file descriptor (``capfd``), so that a line logged by
Dask's own handlers would count as well.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import socket
import threading
import time
import warnings
from pathlib import Path

import pytest

from design_texts import CUBIC
from hexiso.cli import main

DATA = Path(__file__).resolve().parent / "data"

#: tests/cli/test_montecarlo_cli.py's valid spec (Sobol, per-strut stiffness, mass, joints).
REVIEW = """
[uncertainty]
samples = 3000
seed = 1
method = "sobol"
chunk_size = 1024
[uncertainty.vary]
"struts.stiffness" = { relative_sigma = 0.05, per_strut = true }
"payload.mass" = { relative_sigma = 0.02 }
"hexapod.payload_joints" = { sigma = 2e-4 }
[uncertainty.requirements]
kappa = { max = 2.95 }
"""
#: Plain Monte Carlo over every kind of key, with a correlation and the transmissibility.
WIDE = """
[uncertainty]
samples = 1500
seed = 4
method = "random"
chunk_size = 512
outputs = ["modes", "transmissibility"]
correlations = [["payload.mass", "hexapod.height", 0.5]]
[uncertainty.vary]
"struts.stiffness" = { distribution = "uniform", relative_half_width = 0.08 }
"payload.mass" = { sigma = 0.3 }
"payload.center_of_mass" = { sigma = 1e-3 }
"payload.inertia" = INERTIA
"hexapod.height" = { distribution = "uniform", half_width = 5e-4 }
"hexapod.base_radius" = { relative_sigma = 0.01 }
[uncertainty.requirements]
kappa = { max = 3.0 }
f1_hz = { min = 0.9 }
t_10hz_db = { max = -30 }
""".replace(
    "INERTIA", '{ distribution = "truncated-normal", relative_sigma = 0.03, truncate_sigmas = 3 }'
)
HEAD = """
[uncertainty]
samples = 3000
seed = 1
method = "sobol"
chunk_size = 1024
"""


def _file(tmp_path: Path, extra: str, design: str = CUBIC) -> Path:
    p = tmp_path / "d.toml"
    p.write_text(design + extra, encoding="utf-8")
    return p


def _snapshot(root: Path) -> dict[str, tuple[int, int, bytes]]:
    """Every file under ``root``: (inode, mtime ns, content)."""
    out = {}
    for p in sorted(root.rglob("*")):
        if p.is_file():
            st = p.stat()
            out[str(p.relative_to(root))] = (st.st_ino, st.st_mtime_ns, p.read_bytes())
    return out


def _run(capfd, *argv: object) -> tuple[int, str, str]:
    """``hexiso montecarlo ARGV`` with every warning an error; (status, stdout, stderr)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(["montecarlo", *map(str, argv)])
    out, err = capfd.readouterr()
    return code, out, err


def _refused(capfd, tmp_path: Path, argv: list[object], named: str) -> str:
    """The one line of a refusal naming ``named``; nothing under tmp_path changed."""
    before = _snapshot(tmp_path)
    code, out, err = _run(capfd, *argv)
    lines = err.splitlines()
    assert code == 2 and out == "" and len(lines) == 1, err
    assert lines[0].startswith("hexiso montecarlo: error: "), err
    assert named in lines[0] and "Traceback" not in err, err
    assert _snapshot(tmp_path) == before
    return lines[0]


def _json(capfd, *argv: object) -> dict:
    code, out, err = _run(capfd, *argv, "--json", "--workers", 1)
    assert code == 0 and err == "", err
    return json.loads(out)


def _close(a: object, b: object, where: str = "") -> None:
    """Equal structures, floats to 1e-12."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            _close(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15), (where, a, b)
    else:
        assert a == b, (where, a, b)


def _timeless(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k not in ("seconds", "nominal")}


# ----------------------------------------------------------------------------- valid runs
@pytest.mark.parametrize(("name", "spec"), [("sobol_review", REVIEW), ("random_wide", WIDE)])
def test_a_valid_run_gives_the_numbers_it_gave_before_the_checks(tmp_path, capfd, name, spec):
    before = json.loads((DATA / "montecarlo_before.json").read_text(encoding="utf-8"))[name]
    _close(_timeless(_json(capfd, _file(tmp_path, spec))), _timeless(before))


def test_a_wide_tolerance_whose_draws_are_all_physical_runs_without_a_warning(tmp_path, capfd):
    # 13 % on the strut stiffness reaches zero at 7.7 sigmas, inside the sampler's 8.22:
    # the run's own draws are looked at, and none of its 3000 is there
    spec = HEAD + '[uncertainty.vary]\n"struts.stiffness" = { relative_sigma = 0.13 }\n'
    doc = _json(capfd, _file(tmp_path, spec))
    assert doc["samples"] == 3000 and doc["percentiles"]["f1_hz"]["p1"] > 0
    # a wide tolerance bounded by its distribution runs as well
    spec = HEAD + (
        '[uncertainty.vary]\n"payload.mass" = { distribution = "truncated-normal", '
        "relative_sigma = 0.4, truncate_sigmas = 2 }\n"
    )
    assert _json(capfd, _file(tmp_path, spec))["samples"] == 3000


# ----------------------------------------------------------------------------- non-physical
FLAT = CUBIC.replace("inertia = [0.19728, 0.19728, 0.20323]", "inertia = [0.1, 0.1, 0.19]")


@pytest.mark.parametrize(
    ("vary", "named", "design"),
    [
        ('"payload.mass" = { relative_sigma = 0.5 }', '"payload.mass".relative_sigma', CUBIC),
        ('"payload.mass" = { sigma = 5.0 }', '"payload.mass".sigma', CUBIC),
        (
            '"payload.mass" = { distribution = "uniform", half_width = 20.0 }',
            '"payload.mass".half_width',
            CUBIC,
        ),
        ('"payload.inertia" = { relative_sigma = 0.6 }', '"payload.inertia".relative_sigma', CUBIC),
        # positive moments, but a flat payload's draws break the triangle inequality
        ('"payload.inertia" = { relative_sigma = 0.05 }', "triangle inequality", FLAT),
        (
            '"struts.stiffness" = { relative_sigma = 0.5, per_strut = true }',
            '"struts.stiffness".relative_sigma',
            CUBIC,
        ),
        ('"struts.stiffness" = { sigma = 1000.0 }', '"struts.stiffness".sigma', CUBIC),
    ],
)
def test_a_tolerance_with_non_physical_draws_is_refused_before_the_run(
    tmp_path, capfd, vary, named, design
):
    f = _file(tmp_path, HEAD + "[uncertainty.vary]\n" + vary + "\n", design)
    line = _refused(capfd, tmp_path, [f, "--out", tmp_path / "run", "--workers", 1], named)
    assert "uncertainty.vary." in line and "of the 3000 draws" in line and "%" in line
    assert not (tmp_path / "run").exists()


def test_the_share_of_non_physical_draws_is_the_runs_own(tmp_path, capfd):
    # relative_sigma 0.5: a mass <= 0 below -2 sigmas, 2.3 % of a normal distribution
    f = _file(tmp_path, HEAD + '[uncertainty.vary]\n"payload.mass" = { relative_sigma = 0.5 }\n')
    line = _refused(capfd, tmp_path, [f], "payload.mass")
    assert "69 of the 3000 draws, 2.3 %" in line, line
    # --samples changes the draws counted
    line = _refused(capfd, tmp_path, [f, "--samples", 1000], "payload.mass")
    assert "of the 1000 draws" in line, line


# ----------------------------------------------------------------------------- scheduler
@pytest.fixture
def closed_port():
    """A local TCP port nobody listens on."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Server:
    """A local TCP server that answers every connection with ``answer`` (or nothing)."""

    def __init__(self, answer: bytes | None) -> None:
        self.answer = answer
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                c, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(c)
            if self.answer is not None:
                c.sendall(self.answer)

    def close(self) -> None:
        self.sock.close()
        for c in self.conns:
            c.close()


@pytest.fixture
def server(request):
    s = _Server(request.param)
    yield s
    s.close()


@pytest.mark.parametrize(
    "address",
    [
        "not an address",
        "",
        "127.0.0.1:8786",
        "http://127.0.0.1:8786",
        "inproc://127.0.0.1/1/2",
        "ucx://10.0.0.5:8786",
        "tcp://10.0.0.5",
        "tcp://10.0.0.5:0",
        "tcp://10.0.0.5:65536",
        "tcp://bad_host:8786",
        "tcp://:8786",
        "tcp://[not-ipv6]:8786",
        "tcp://10.0.0.5:8786/path",
    ],
)
def test_a_malformed_scheduler_address_is_refused(tmp_path, capfd, address):
    f = _file(tmp_path, REVIEW)
    line = _refused(
        capfd, tmp_path, [f, "--scheduler", address, "--out", tmp_path / "r"], "--scheduler"
    )
    assert "tcp://HOST:PORT or tls://HOST:PORT" in line and "trust" in line


def test_the_files_scheduler_key_is_checked_as_the_option(tmp_path, capfd, closed_port):
    spec = REVIEW.replace("chunk_size = 1024", 'chunk_size = 1024\nscheduler = "ws://h:8786"')
    _refused(capfd, tmp_path, [_file(tmp_path, spec)], "uncertainty.scheduler = 'ws://h:8786'")
    spec = REVIEW.replace(
        "chunk_size = 1024", f'chunk_size = 1024\nscheduler = "tcp://127.0.0.1:{closed_port}"'
    )
    line = _refused(capfd, tmp_path, [_file(tmp_path, spec)], "uncertainty.scheduler")
    assert "Connection refused" in line


@pytest.mark.parametrize("scheme", ["tcp", "tls"])
def test_a_scheduler_address_nobody_listens_on_is_one_line_at_once(
    tmp_path, capfd, closed_port, scheme
):
    t0 = time.monotonic()
    address = f"{scheme}://127.0.0.1:{closed_port}"
    line = _refused(
        capfd, tmp_path, [_file(tmp_path, REVIEW), "--scheduler", address], "--scheduler"
    )
    assert "cannot connect to 127.0.0.1" in line and time.monotonic() - t0 < 5


@pytest.mark.parametrize(
    "server",
    [b"HTTP/1.1 400 Bad Request\r\n\r\n", b"\xff" * 64, b"garbage"],
    indirect=True,
)
def test_a_server_that_answers_garbage_is_one_line(tmp_path, capfd, server, monkeypatch):
    # "HTTP/1.1" read as Dask's frame count asks for 3 EiB; 7 bytes are less than a header
    from hexiso.uncertainty import executor

    monkeypatch.setattr(executor, "CONNECT_TIMEOUT_S", 2.0)
    address = f"tcp://127.0.0.1:{server.port}"
    line = _refused(
        capfd, tmp_path, [_file(tmp_path, REVIEW), "--scheduler", address], "--scheduler"
    )
    assert "did not answer as a Dask scheduler" in line or "no Dask answer" in line, line


@pytest.mark.parametrize("server", [None], indirect=True)
def test_a_silent_server_is_refused_within_the_timeout(tmp_path, capfd, server, monkeypatch):
    from hexiso.uncertainty import executor

    assert executor.CONNECT_TIMEOUT_S == 10.0  # what --help and docs/montecarlo.md state
    monkeypatch.setattr(executor, "CONNECT_TIMEOUT_S", 1.0)
    t0 = time.monotonic()
    address = f"tcp://127.0.0.1:{server.port}"
    line = _refused(
        capfd, tmp_path, [_file(tmp_path, REVIEW), "--scheduler", address], "--scheduler"
    )
    assert "no Dask answer" in line and "within 1 s" in line
    assert time.monotonic() - t0 < 3


def test_a_tls_scheduler_without_dask_certificates_is_one_line(tmp_path, capfd):
    s = _Server(None)
    try:
        address = f"tls://127.0.0.1:{s.port}"
        line = _refused(
            capfd, tmp_path, [_file(tmp_path, REVIEW), "--scheduler", address], "--scheduler"
        )
    finally:
        s.close()
    assert "TLS" in line, line


def test_a_local_dask_scheduler_by_address_gives_the_local_results(tmp_path, capfd):
    # and resumes a local run: the scheduler is not part of the run (a cluster started
    # again after its jobs ended has another address)
    distributed = pytest.importorskip("distributed")
    f, out = _file(tmp_path, REVIEW), tmp_path / "run"
    local = _json(capfd, f, "--out", out)
    (out / "chunks" / "chunk-000002.parquet").unlink()
    with distributed.LocalCluster(
        n_workers=1, processes=False, protocol="tcp://", dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://")
        dask = _json(capfd, f, "--scheduler", address)
        resumed = _json(capfd, f, "--scheduler", address, "--out", out, "--resume")
    _close(_timeless(dask), _timeless(local))
    _close(_timeless(resumed), _timeless(local))


# ----------------------------------------------------------------------------- --out
def test_out_under_proc_or_under_a_file_is_refused_before_any_work(tmp_path, capfd):
    f = _file(tmp_path, REVIEW)
    _refused(capfd, tmp_path, [f, "--out", "/proc/hexiso-run"], "--out = '/proc/hexiso-run'")
    _refused(capfd, tmp_path, [f, "--out", "/proc"], "--out = '/proc'")
    plain = tmp_path / "plain.txt"
    plain.write_text("keep me", encoding="utf-8")
    line = _refused(capfd, tmp_path, [f, "--out", plain / "run"], "--out")
    assert "is a file" in line
    _refused(capfd, tmp_path, [f, "--out", plain], "--out")
    assert plain.read_text(encoding="utf-8") == "keep me"
    (tmp_path / "odd").mkdir()
    (tmp_path / "odd" / "chunks").write_text("not a folder", encoding="utf-8")
    _refused(capfd, tmp_path, [f, "--out", tmp_path / "odd", "--resume"], "--out")


def test_out_with_an_earlier_runs_files_needs_resume(tmp_path, capfd):
    f, out = _file(tmp_path, REVIEW), tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}", encoding="utf-8")
    line = _refused(capfd, tmp_path, [f, "--out", out], "--out")
    assert "--resume" in line and "summary.json" in line
    # an empty folder is fine
    (out / "summary.json").unlink()
    assert _json(capfd, f, "--out", out)["samples"] == 3000


# ----------------------------------------------------------------------------- --resume
def _chunks(out: Path) -> list[Path]:
    return sorted((out / "chunks").iterdir())


def test_resume_over_bad_chunks_recomputes_them_and_leaves_the_good_ones(tmp_path, capfd):
    f, out = (
        _file(tmp_path, REVIEW.replace("chunk_size = 1024", "chunk_size = 512")),
        tmp_path / "r",
    )
    whole = _json(capfd, f, "--out", out)
    files = _chunks(out)
    assert len(files) == 6
    original = [p.read_bytes() for p in files]
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    for i, data in enumerate(original):  # recorded when written
        rec = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
        assert manifest["chunks"][f"{i:06d}"] == rec
    # chunk 1 cut short (a full disk, a copy stopped): pyarrow's ArrowInvalid before
    files[1].write_bytes(original[1][: len(original[1]) // 2])
    # chunk 3 of the same size, one byte changed
    files[3].write_bytes(original[3][:100] + bytes([original[3][100] ^ 0xFF]) + original[3][101:])
    # chunk 4 written, but the run killed before the manifest recorded it
    del manifest["chunks"]["000004"]
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2), encoding="utf-8")
    good = [0, 2, 5]
    kept = {i: _snapshot(out / "chunks")[files[i].name] for i in good}
    again = _json(capfd, f, "--out", out, "--resume")
    _close(_timeless(again), _timeless(whole))
    for i in good:  # byte for byte, and never rewritten (the same inode and mtime)
        assert _snapshot(out / "chunks")[files[i].name] == kept[i]
    assert [p.read_bytes() for p in files] == original  # the bad ones computed again
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    assert sorted(manifest["chunks"]) == [f"{i:06d}" for i in range(6)]
    # a resume of the finished run only reads its chunks and its manifest
    chunks, meta = _snapshot(out / "chunks"), _snapshot(out)["manifest.json"]
    _close(_timeless(_json(capfd, f, "--out", out, "--resume")), _timeless(whole))
    assert _snapshot(out / "chunks") == chunks and _snapshot(out)["manifest.json"] == meta


# ----------------------------------------------------------------------------- bounds
BOUNDS = REVIEW.replace(
    '"hexapod.payload_joints" = { sigma = 2e-4 }',
    '"hexapod.payload_joints" = { sigma = 2e-4 }\n"hexapod.height" = { sigma = 1e-4 }',
)


@pytest.mark.parametrize(
    ("old", "new", "named"),
    [
        ("seed = 1", "seed = 9223372036854775808", "uncertainty.seed"),
        ("seed = 1", "seed = -1", "uncertainty.seed"),
        ("samples = 3000", "samples = 1000000001", "uncertainty.samples"),
        ("chunk_size = 1024", "chunk_size = 1", "uncertainty.chunk_size"),
        ("chunk_size = 1024", "chunk_size = 2097152", "uncertainty.chunk_size"),
        ("chunk_size = 1024", "chunk_size = 1024\nlos_points = 10001", "uncertainty.los_points"),
        ("chunk_size = 1024", "chunk_size = 1024\noutputs = []", "uncertainty.outputs"),
        ('method = "sobol"', 'method = "halton"', "uncertainty.method"),
        (
            "chunk_size = 1024",
            'chunk_size = 1024\nscheduler = "tcp://h:99999"',
            "uncertainty.scheduler",
        ),
        ("relative_sigma = 0.02 }", "relative_sigma = 1.5 }", '"payload.mass".relative_sigma'),
        ("{ sigma = 2e-4 }", "{ sigma = 2.0 }", '"hexapod.payload_joints".sigma'),
        (
            '"hexapod.height" = { sigma = 1e-4 }',
            '"hexapod.height" = { distribution = "truncated-normal", sigma = 1e-4, '
            "truncate_sigmas = 11 }",
            '"hexapod.height".truncate_sigmas',
        ),
        (
            '"payload.mass" = { relative_sigma = 0.02 }',
            '"hexapod.base_pair_angle_deg" = { sigma = 100.0 }',
            '"hexapod.base_pair_angle_deg".sigma',
        ),
        ("kappa = { max = 2.95 }", "colour = { max = 1 }", "uncertainty.requirements.colour"),
        (
            "kappa = { max = 2.95 }",
            "rms_los_arcsec = { max = 0.1 }",
            "uncertainty.requirements.rms_los_arcsec",
        ),
        # a requirement named as an input column, or as a chunk file's input column
        (
            "kappa = { max = 2.95 }",
            '"struts.stiffness[1]" = { max = 1 }',
            'uncertainty.requirements."struts.stiffness[1]"',
        ),
        ("kappa = { max = 2.95 }", '"d:kappa" = { max = 3 }', 'requirements."d:kappa"'),
        ("kappa = { max = 2.95 }", "kappa = { max = 0.5 }", "uncertainty.requirements.kappa.max"),
        ("kappa = { max = 2.95 }", "f1_hz = { min = -1 }", "uncertainty.requirements.f1_hz.min"),
        ("kappa = { max = 2.95 }", "kappa = { max = nan }", "uncertainty.requirements.kappa.max"),
        (
            "kappa = { max = 2.95 }",
            "kappa = { min = 3, max = 2 }",
            "uncertainty.requirements.kappa",
        ),
        (
            "chunk_size = 1024",
            'chunk_size = 1024\ncorrelations = [["payload.mass", "struts.stiffness", 1.0]]',
            "uncertainty.correlations",
        ),
        (
            "chunk_size = 1024",
            "chunk_size = 1024\ncorrelations = ["
            '["payload.mass", "hexapod.height", 0.2], ["hexapod.height", "payload.mass", 0.4]]',
            "uncertainty.correlations",
        ),
    ],
)
def test_every_key_of_uncertainty_has_bounds_checked_at_reading(tmp_path, capfd, old, new, named):
    assert old in BOUNDS, old
    f = _file(tmp_path, BOUNDS.replace(old, new, 1))
    _refused(capfd, tmp_path, [f, "--out", tmp_path / "run"], named)


def test_the_draw_bounds_are_the_design_files(tmp_path):
    from hexiso.io import config, struts
    from hexiso.uncertainty import physical

    assert physical.MASS_RANGE_KG == config.MASS_RANGE_KG
    assert physical.INERTIA_RANGE_KGM2 == (config.MIN_INERTIA_KGM2, config.MAX_INERTIA_KGM2)
    assert struts.STRUT_BOUNDS["stiffness"][:2] == physical.STIFFNESS_RANGE_N_PER_M


# ----------------------------------------------------------------------------- names
def test_input_columns_and_output_quantities_never_collide(tmp_path, capfd):
    from hexiso.io.uncertainty import REQUIREMENT_BOUNDS
    from hexiso.uncertainty.run import INPUT_PREFIX
    from hexiso.uncertainty.spec import QUANTITIES, VARIABLE_KEYS, Distribution, Variation

    outputs = {q for qs in QUANTITIES.values() for q in qs}
    assert set(REQUIREMENT_BOUNDS) == outputs  # every quantity has its requirement bounds
    columns = set()
    for key, info in VARIABLE_KEYS.items():
        for per in (False, True) if info.per_strut else (False,):
            v = Variation(key, Distribution("normal", 0.01, info.relative), per_strut=per)
            columns |= set(v.column_names())
    assert not columns & outputs
    assert not any(q.startswith(INPUT_PREFIX) for q in outputs)
    assert not any(c.startswith(INPUT_PREFIX) for c in columns)
    # in a chunk file every input column carries the prefix, every output none
    out = tmp_path / "run"
    _json(capfd, _file(tmp_path, REVIEW), "--out", out)
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    ins = [c for c in manifest["columns"] if c.startswith(INPUT_PREFIX)]
    outs = [c for c in manifest["columns"] if not c.startswith(INPUT_PREFIX)]
    assert {c[len(INPUT_PREFIX) :] for c in ins} <= columns and set(outs) <= outputs
    assert len(ins) == 6 + 1 + 18 and len(outs) == 8


def test_a_refusal_leaves_nothing_beside_out(tmp_path, capfd):
    # the design file is unchanged by every refusal above (the snapshot of tmp_path); no
    # temporary or lock is left beside --out either
    f = _file(tmp_path, HEAD + '[uncertainty.vary]\n"payload.mass" = { relative_sigma = 0.5 }\n')
    _refused(capfd, tmp_path, [f, "--out", tmp_path / "run"], "payload.mass")
    assert sorted(os.listdir(tmp_path)) == ["d.toml"]
