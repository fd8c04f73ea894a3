"""Campaigns on a Dask cluster: the local pool's rows, a killed worker or client losing nothing, bad addresses.

And a cluster that speaks TLS only, with certificates made here: flown with the certificates of the
options or of the Dask configuration; refused, in one line and at once, without them or with others.
"""

import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

distributed = pytest.importorskip("distributed")

from templates import PARAMETRIC, row_key  # noqa: E402 - after the skip: the shared campaign files

from pncag_fdm.studies.campaign import load_campaign, read_rows, run_campaign  # noqa: E402

#: a campaign slow enough to stop mid-way: 36 encounters on the scalar point-mass path (the 3D law), 3 a chunk
SLOW = PARAMETRIC.replace("encounters = 12", "encounters = 36").replace("[campaign]", "[campaign]\ncompiled = false")
SLOW_CHUNK = 3


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes of one thread each, as `dask worker --nworkers 2 --nthreads 1` starts them.

    The scheduler's HTTP server on a free port: it starts even without a dashboard, and on its default
    8787, taken by another cluster on the machine, it warns (an error under this suite's filterwarnings).
    """
    kw = {"scheduler_port": 0, "dashboard_address": "127.0.0.1:0"}
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, **kw) as c:
        yield c


@pytest.fixture(scope="module")
def slow_reference(tmp_path_factory):
    """The SLOW campaign flown uninterrupted on the local pool: its file and its rows."""
    folder = tmp_path_factory.mktemp("slow")
    path = folder / "slow.toml"
    path.write_text(SLOW)
    run_campaign(load_campaign(path), folder / "ref", progress=False, chunk=SLOW_CHUNK, figures=False)
    return path, read_rows(folder / "ref")


def _parts(out):
    return {p.name: p.stat().st_mtime_ns for p in (out / "flights").glob("part-*.parquet")}


def _wait_for_parts(out, n, proc_or_thread, timeout_s=120.0):
    deadline = time.monotonic() + timeout_s
    alive = proc_or_thread.is_alive if hasattr(proc_or_thread, "is_alive") else lambda: proc_or_thread.poll() is None
    while len(_parts(out)) < n and time.monotonic() < deadline and alive():
        time.sleep(0.02)


def test_the_cluster_flies_the_local_pools_rows_and_trajectories(cluster, tmp_path):
    """The same rows to the bit, and the same trajectory files to the byte, written by the client."""
    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC)  # 12 encounters
    cfg = load_campaign(path)
    kw = {"progress": False, "chunk": 3, "save_trajectories": True, "every_s": 2.0, "figures": False}
    local = run_campaign(cfg, tmp_path / "local", **kw)
    remote = run_campaign(cfg, tmp_path / "remote", scheduler=cluster.scheduler_address, **kw)
    assert remote == local and local["encounters"] == 12
    rows = read_rows(tmp_path / "remote")
    assert len(rows) == 24 and row_key(rows) == row_key(read_rows(tmp_path / "local"))
    assert sorted(_parts(tmp_path / "remote")) == [f"part-{i:09d}.parquet" for i in range(0, 12, 3)]
    files = sorted((tmp_path / "local" / "trajectories").glob("*.csv"))
    assert len(files) == 24
    for f in files:
        assert (tmp_path / "remote" / "trajectories" / f.name).read_bytes() == f.read_bytes(), f.name
    assert not list((tmp_path / "remote").rglob(".*.tmp"))


class _Tagged:
    """A stand-in campaign whose state is a fresh tag: which worker flew which chunk with which state."""

    def setup(self):
        import uuid

        return uuid.uuid4().hex

    def fly(self, state, start, stop):
        time.sleep(0.05)
        return os.getpid(), state


def test_each_worker_builds_its_state_once_and_reuses_it(cluster):
    from pncag_fdm.studies.cluster import fly_chunks

    seen = {}
    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        fly_chunks(client, _Tagged(), [(i, i + 1) for i in range(12)], lambda a, b, r: seen.update({a: r}),
                   identity="tagged-test")  # fmt: skip
        plugins = client.run(lambda dask_worker: sorted(dask_worker.plugins))
    assert len(plugins) == 2 and not any(p.startswith("pncag-campaign-") for ps in plugins.values() for p in ps)
    assert sorted(seen) == list(range(12))
    states = {}
    for pid, state in seen.values():
        states.setdefault(pid, set()).add(state)
    assert all(len(s) == 1 for s in states.values()) and 1 <= len(states) <= 2, states


@pytest.mark.slow
def test_a_worker_killed_mid_campaign_loses_nothing(cluster, slow_reference, tmp_path):
    """SIGKILL to a busy worker once parts exist: its chunks fly again elsewhere; every flight once."""
    path, reference = slow_reference
    out = tmp_path / "o"
    outcome = {}

    def fly():
        try:
            outcome["stats"] = run_campaign(load_campaign(path), out, progress=False, chunk=SLOW_CHUNK, figures=False,
                                            scheduler=cluster.scheduler_address)  # fmt: skip
        except BaseException as exc:  # noqa: BLE001 - handed to the test below
            outcome["error"] = exc

    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        thread = threading.Thread(target=fly)
        thread.start()
        _wait_for_parts(out, 2, thread)
        busy = [w for w, keys in client.processing().items() if keys]
        pids = client.run(os.getpid)
        assert busy and 2 <= len(_parts(out)) < 12, "the campaign finished before a worker could be killed"
        os.kill(pids[busy[0]], signal.SIGKILL)
        thread.join(timeout=300)
        assert not thread.is_alive() and "error" not in outcome, outcome.get("error")
        assert pids[busy[0]] not in client.run(os.getpid).values()  # it was killed (the nanny started another)
    rows = read_rows(out)
    assert sorted((r["encounter"], r["avoidance"]) for r in rows) == sorted(
        (i, a) for i in range(36) for a in ("none", "pncag")
    )  # nothing lost, nothing twice
    assert row_key(rows) == row_key(reference) and outcome["stats"]["encounters"] == 36


@pytest.mark.slow
def test_a_killed_client_started_again_resumes(cluster, slow_reference, tmp_path):
    """`pncag campaign --scheduler` killed with SIGKILL after some parts; the same command finishes the campaign."""
    path, reference = slow_reference
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "pncag_fdm", "campaign", str(path), "--out", str(out), "--quiet"]
    cmd += ["--scheduler", cluster.scheduler_address]
    env = {**os.environ, "PNCAG_CAMPAIGN_CHUNK": str(SLOW_CHUNK)}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for_parts(out, 2, proc)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _parts(out)
    assert 2 <= len(before) < 12, "killed too late to test a resume"
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # quiet: none of distributed's log lines
    assert "campaign small: 36 encounters, 0 with a failed flight, 0 rejected, 0 redrawn" in done.stdout
    after = _parts(out)
    assert len(after) == 12 and all(after[n] == t for n, t in before.items())  # what was written stays
    rows = read_rows(out)
    assert sorted((r["encounter"], r["avoidance"]) for r in rows) == sorted(
        (i, a) for i in range(36) for a in ("none", "pncag")
    )
    assert row_key(rows) == row_key(reference)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--scheduler", "localhost"], "expected HOST:PORT or SCHEME://HOST:PORT"),
        (["--scheduler", "tcp://localhost:http"], "expected HOST:PORT"),
        (["--scheduler", "tcp://127.0.0.1:70000"], "expected HOST:PORT"),
        (["--scheduler", "http://127.0.0.1:8786"], "unknown scheme 'http'"),
        (["--scheduler", " tcp://127.0.0.1:8786"], "expected HOST:PORT"),
        (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "--workers: not with --scheduler"),
        (["--connect-timeout", "1"], "--connect-timeout: only with --scheduler"),
        (["--scheduler", "127.0.0.1:{port}", "--connect-timeout", "0.5"], "no Dask scheduler answered within 0.5 s"),
        (["--tls-cert", "/nonexistent/pncag-cert.pem"], "--tls-cert: only with --scheduler"),
        (["--tls-ca-file", "/nonexistent/pncag-ca.pem"], "--tls-ca-file: only with --scheduler"),
        (
            ["--scheduler", "tls://127.0.0.1:{port}", "--tls-cert", "/nonexistent/c.pem"],
            "--tls-cert /nonexistent/c.pem: no such file",
        ),
        (["--scheduler", "tls://127.0.0.1:{port}", "--tls-key", "/"], "--tls-key /: is a folder, expected a PEM file"),
        (
            ["--scheduler", "tls://127.0.0.1:{port}"],
            "give --tls-ca-file, --tls-cert, --tls-key (or the Dask configuration",
        ),
    ],
)
def test_a_bad_scheduler_is_one_line_exit_2_and_no_folder(tmp_path, capsys, args, match):
    from pncag_fdm.cli import main

    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC)
    args = [a.format(port=_free_port()) for a in args]
    assert main(["campaign", str(path), "--out", str(tmp_path / "o"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag: error: ") and match in err, err
    assert not (tmp_path / "o").exists()


def test_the_package_imports_no_dask():
    code = "import sys, pncag_fdm, pncag_fdm.studies.campaign, pncag_fdm.cli; "
    code += "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_quiet_logging_holds_distributed_to_warnings_and_restores_its_levels():
    import logging

    from pncag_fdm.studies.cluster import quiet_logging

    root, client = logging.getLogger("distributed"), logging.getLogger("distributed.client")
    was = root.level, client.level
    try:
        root.setLevel(logging.INFO)
        client.setLevel(logging.DEBUG)
        with quiet_logging():
            assert root.level == client.level == logging.WARNING
            assert not logging.getLogger("distributed.worker").isEnabledFor(logging.INFO)
        assert (root.level, client.level) == (logging.INFO, logging.DEBUG)
    finally:
        root.setLevel(was[0])
        client.setLevel(was[1])


# -- a cluster that speaks TLS only ------------------------------------------------------------------------------


def _make_certificates(folder, name):
    """A CA of its own and one certificate it signed (for 127.0.0.1), for scheduler, workers and client alike.

    The files ``folder/ca.pem``, ``cert.pem`` and ``key.pem`` (unencrypted), as ``{"ca": ..., "cert": ..., "key": ...}``
    """
    import datetime
    import ipaddress

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    folder.mkdir(parents=True)
    now = datetime.datetime.now(datetime.UTC)

    def certificate(subject, issuer, public_key):  # valid from an hour ago for two days
        return (
            x509.CertificateBuilder()
            .subject_name(subject)
            .issuer_name(issuer)
            .public_key(public_key)
            .serial_number(x509.random_serial_number())
            .not_valid_before(now - datetime.timedelta(hours=1))
            .not_valid_after(now + datetime.timedelta(days=2))
        )

    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"{name} test CA")])
    unused = ("content_commitment", "key_encipherment", "data_encipherment", "key_agreement")
    unused += ("encipher_only", "decipher_only")
    usage = x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True, **dict.fromkeys(unused, False))
    ca = (
        certificate(ca_name, ca_name, ca_key.public_key())
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(usage, critical=True)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    key = ec.generate_private_key(ec.SECP256R1())
    node = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"{name} node")])
    cert = (
        certificate(node, ca_name, key.public_key())
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.SubjectAlternativeName([x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]), critical=False)
        .add_extension(
            x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False
        )
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    files = {"ca": folder / "ca.pem", "cert": folder / "cert.pem", "key": folder / "key.pem"}
    files["ca"].write_bytes(ca.public_bytes(serialization.Encoding.PEM))
    files["cert"].write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    files["key"].write_bytes(
        key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8, serialization.NoEncryption())
    )
    return {k: str(v) for k, v in files.items()}


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    """The TLS cluster's certificates, and those of another CA that cluster does not know."""
    pytest.importorskip("cryptography")
    folder = tmp_path_factory.mktemp("tls")
    return _make_certificates(folder / "cluster", "cluster"), _make_certificates(folder / "other", "other")


@pytest.fixture(scope="module")
def tls_cluster(certificates):
    """One worker process of one thread; scheduler and worker speak TLS only and ask every peer for a certificate.

    As `dask scheduler --protocol tls --tls-ca-file --tls-cert --tls-key` and `dask worker` with the same
    options start them. The client certificate is that of the cluster's own connections to its scheduler.
    """
    ours = certificates[0]
    roles = {f"tls_{r}_{f}": ours[f] for r in ("scheduler", "worker", "client") for f in ("cert", "key")}
    security = distributed.Security(tls_ca_file=ours["ca"], require_encryption=True, **roles)
    kw = {"scheduler_port": 0, "dashboard_address": "127.0.0.1:0", "host": "127.0.0.1", "protocol": "tls://"}
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1, security=security, **kw) as c:
        assert c.scheduler_address.startswith("tls://127.0.0.1:")
        yield c


@pytest.fixture(scope="module")
def parametric(tmp_path_factory):
    """The PARAMETRIC campaign's file and its rows flown on the local pool."""
    folder = tmp_path_factory.mktemp("parametric")
    path = folder / "c.toml"
    path.write_text(PARAMETRIC)  # 12 encounters
    run_campaign(load_campaign(path), folder / "local", progress=False, chunk=3, figures=False)
    return path, read_rows(folder / "local")


def _tls_options(files):
    return ["--tls-ca-file", files["ca"], "--tls-cert", files["cert"], "--tls-key", files["key"]]


def _pncag(*args, timeout_s=300):
    """The command `pncag ARGS` in a process of its own (no DASK_ variable): its status, output, errors and seconds."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("DASK_")}
    start = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "pncag_fdm", *args], env=env, capture_output=True, text=True, timeout=timeout_s
    )
    return done.returncode, done.stdout, done.stderr, time.monotonic() - start


def test_a_tls_cluster_flies_the_local_pools_rows_with_the_certificates_of_the_options(
    tls_cluster, certificates, parametric, tmp_path
):
    """`pncag campaign --scheduler tls://... --tls-ca-file --tls-cert --tls-key`: the same rows, not a log line."""
    path, reference = parametric
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", tls_cluster.scheduler_address]
    status, printed, err, _ = _pncag(*args, *_tls_options(certificates[0]))
    assert status == 0, err
    assert err == ""  # quiet: none of distributed's log lines
    assert printed.startswith("campaign small: 12 encounters, 0 "), printed
    rows = read_rows(out)
    assert len(rows) == 24 and row_key(rows) == row_key(reference)


def test_a_tls_cluster_flies_the_local_pools_rows_with_the_certificates_of_the_dask_config(
    tls_cluster, certificates, parametric, tmp_path
):
    """No --tls-* option: the files of distributed.comm.tls.ca-file, .client.cert and .client.key."""
    import dask

    from pncag_fdm.cli import main

    path, reference = parametric
    ours = certificates[0]
    config = {
        "distributed.comm.tls.ca-file": ours["ca"],
        "distributed.comm.tls.client.cert": ours["cert"],
        "distributed.comm.tls.client.key": ours["key"],
    }
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", tls_cluster.scheduler_address]
    with dask.config.set(config):
        assert main([*args, "--figures", str(tmp_path / "figures")]) == 0
    rows = read_rows(out)
    assert len(rows) == 24 and row_key(rows) == row_key(reference)


def test_a_sweep_flies_on_a_tls_cluster_with_the_certificates_of_the_options(tls_cluster, certificates, tmp_path):
    """`pncag sweep --scheduler tls://... --tls-*`: every value's campaign flown there (the options reach each)."""
    from pncag_fdm.cli import main

    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC.replace("encounters = 12", "encounters = 3"))
    out = tmp_path / "sweep"
    args = ["sweep", str(path), "--param", "guidance.navigation_constant", "--values", "3,4", "--quiet"]
    args += ["--out", str(out), "--scheduler", tls_cluster.scheduler_address, *_tls_options(certificates[0])]
    assert main(args) == 0
    for value in ("3", "4"):
        rows = read_rows(out / f"guidance.navigation_constant={value}")
        assert sorted((r["encounter"], r["avoidance"]) for r in rows) == [
            (i, a) for i in range(3) for a in ("none", "pncag")
        ], value


def test_tls_without_certificates_is_one_line_at_once_and_no_folder(tls_cluster, parametric, tmp_path):
    """Refused before connecting: not after the connect timeout, nor held up at exit by a half-made client."""
    path, _ = parametric
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", tls_cluster.scheduler_address]
    status, printed, err, seconds = _pncag(*args, "--connect-timeout", "60")
    assert status == 2 and printed == ""
    assert err.count("\n") == 1 and err.startswith("pncag: error: "), err
    assert "give --tls-ca-file, --tls-cert, --tls-key (or the Dask configuration distributed.comm.tls.ca-file" in err
    assert seconds < 20.0, seconds  # the process's start included: far from the 60 s timeout
    assert not out.exists()


@pytest.mark.parametrize(
    ("scheme", "files", "match"),
    [
        ("tcp", None, "the scheduler closed the connection (a scheduler that requires TLS needs a tls:// address"),
        ("tcp", "ours", "encryption is required (TLS certificates given): expected a tls:// address"),
        ("tls", "client of another CA", "is this client's certificate (--tls-cert) signed by the scheduler's CA?"),
        ("tls", "another CA", "the TLS handshake failed: the scheduler's certificate is not signed by the CA of"),
    ],
)
def test_tcp_to_the_tls_cluster_or_other_certificates_is_one_line_and_no_folder(
    tls_cluster, certificates, parametric, tmp_path, scheme, files, match
):
    """The real command: exit 2, one line on stderr and nothing else, well within the connect timeout."""
    path, _ = parametric
    ours, other = certificates
    given = {
        None: [],
        "ours": _tls_options(ours),
        "client of another CA": _tls_options({**other, "ca": ours["ca"]}),
        "another CA": _tls_options(other),
    }[files]
    address = scheme + "://" + tls_cluster.scheduler_address.removeprefix("tls://")
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", address, "--connect-timeout", "60"]
    status, printed, err, seconds = _pncag(*args, *given)
    assert status == 2 and printed == ""
    assert err.count("\n") == 1 and err.startswith(f"pncag: error: --scheduler {address}: ") and match in err, err
    assert seconds < 20.0, seconds
    assert not out.exists()


def test_tls_to_a_tcp_scheduler_is_one_line_and_no_folder(cluster, certificates, parametric, tmp_path):
    """The real command, certificates given, to a scheduler without TLS: one line, and no wait at exit.

    (The client's start can fail there past distributed's own clean-up; the half-made client is closed
    at once, not by its finalizer at exit, which would wait twice the timeout and print a traceback.)
    """
    path, _ = parametric
    address = "tls://" + cluster.scheduler_address.removeprefix("tcp://")
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", address, "--connect-timeout", "60"]
    status, printed, err, seconds = _pncag(*args, *_tls_options(certificates[0]))
    assert status == 2 and printed == ""
    assert (
        err.count("\n") == 1
        and err.startswith(f"pncag: error: --scheduler {address}: ")
        and "(a tcp:// scheduler?)" in err
    ), err
    assert seconds < 20.0, seconds
    assert not out.exists()


#: a missing file of the Dask configuration
_NO_CA = {"distributed.comm.tls.ca-file": "/nonexistent/ca.pem"}


@pytest.mark.parametrize(
    ("scheme", "files", "config", "match"),
    [
        ("tls", {"ca": "ours", "cert": "ours", "key": "other"}, {}, "cannot load the TLS files (--tls-ca-file "),
        ("tls", {"ca": "ours"}, {}, "give --tls-cert (or the Dask configuration distributed.comm.tls.client.cert)"),
        ("tls", {}, _NO_CA, "distributed.comm.tls.ca-file /nonexistent/ca.pem: no such file"),
        ("tcp", {}, {"distributed.comm.require-encryption": True}, "encryption is required (distributed.comm.requi"),
    ],
)
def test_bad_tls_files_are_one_line_exit_2_and_no_folder(certificates, tmp_path, capsys, scheme, files, config, match):
    """Each found before any connection (no scheduler at that port): one line naming the option or the key."""
    import dask

    from pncag_fdm.cli import main

    named = dict(zip(("ours", "other"), certificates, strict=True))
    options = {"ca": "--tls-ca-file", "cert": "--tls-cert", "key": "--tls-key"}
    given = [a for f, who in files.items() for a in (options[f], named[who][f])]
    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC)
    out = tmp_path / "o"
    args = ["campaign", str(path), "--out", str(out), "--quiet", "--scheduler", f"{scheme}://127.0.0.1:{_free_port()}"]
    with dask.config.set(config):
        assert main([*args, *given]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag: error: ") and match in err, err
    assert not out.exists()


def test_a_sweep_refuses_the_tls_options_without_a_scheduler(tmp_path, capsys):
    from pncag_fdm.cli import main

    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC)
    out = tmp_path / "o"
    args = ["sweep", str(path), "--param", "guidance.navigation_constant", "--values", "3,4", "--out", str(out)]
    assert main([*args, "--tls-key", "/nonexistent/key.pem"]) == 2
    err = capsys.readouterr().err
    assert err == "pncag: error: --tls-key: only with --scheduler (a tls:// Dask scheduler)\n", err
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--connect-timeout", "1"], "pncag: error: --connect-timeout: only with --scheduler\n"),
        (["--scheduler", "127.0.0.1:{port}", "--connect-timeout", "0.5"], "no Dask scheduler answered within 0.5 s"),
    ],
)
def test_a_sweep_takes_the_connect_timeout_of_a_campaign(tmp_path, capsys, extra, match):
    from pncag_fdm.cli import main

    path = tmp_path / "c.toml"
    path.write_text(PARAMETRIC)
    out = tmp_path / "o"
    args = ["sweep", str(path), "--param", "guidance.navigation_constant", "--values", "3,4", "--out", str(out)]
    assert main([*args, "--quiet", *[a.format(port=_free_port()) for a in extra]]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag: error: ") and match in err, err
