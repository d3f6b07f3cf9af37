"""History tests: databases (an SQLite file, and a fresh database on the PostgreSQL server that
BENCH_TEST_POSTGRES_URL names: .ci/run starts one; without it, the PostgreSQL cases are skipped, except in CI), and
offscreen Qt for the GUI's history panel (set before pytest-qt makes the QApplication)."""

import os
import socket
import threading
import uuid
from contextlib import closing

import pytest
import sqlalchemy as sa
from sqlalchemy.pool import NullPool

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

POSTGRES_ENV = "BENCH_TEST_POSTGRES_URL"


def postgres_server() -> str:
    server = os.environ.get(POSTGRES_ENV)
    if not server:
        if os.environ.get("CI"):
            pytest.fail(f"CI must give {POSTGRES_ENV} (.ci/run starts a PostgreSQL cluster)")
        pytest.skip(f"no PostgreSQL server: set {POSTGRES_ENV}=postgresql+psycopg://… (.ci/run starts one)")
    return server


@pytest.fixture
def postgres_url():
    """A new, empty database on the test server (dropped afterwards)."""
    server = postgres_server()
    name = f"bench_test_{uuid.uuid4().hex[:12]}"
    admin = sa.create_engine(server, isolation_level="AUTOCOMMIT", poolclass=NullPool)
    with admin.connect() as connection:
        connection.exec_driver_sql(f'CREATE DATABASE "{name}"')
    yield sa.make_url(server).set(database=name).render_as_string(hide_password=False)
    with admin.connect() as connection:
        connection.exec_driver_sql(f'DROP DATABASE "{name}" WITH (FORCE)')
    admin.dispose()


@pytest.fixture(params=["sqlite", "postgresql"])
def database(request, tmp_path):
    """A history database URL, on each engine the bench supports."""
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'history.sqlite'}"
    return request.getfixturevalue("postgres_url")


class Proxy:
    """A TCP forwarder on 127.0.0.1 to the test server's socket: cutting it is a database gone down."""

    def __init__(self, url: str) -> None:
        target = sa.make_url(url)
        host = target.query.get("host")
        self.target = ("unix", host + f"/.s.PGSQL.{target.port or 5432}") if host else (
            "tcp", (target.host or "127.0.0.1", target.port or 5432))
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.url = target.set(host="127.0.0.1", port=self.port, query={}).render_as_string(hide_password=False)
        self.up = threading.Event()
        self.up.set()
        self.connections: list[socket.socket] = []
        threading.Thread(target=self._accept, daemon=True).start()

    def cut(self) -> None:
        """Refuse and drop every connection, as a stopped server does."""
        self.up.clear()
        for s in self.connections:
            with closing(s):
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
        self.connections.clear()

    def restore(self) -> None:
        self.up.set()

    def close(self) -> None:
        self.cut()
        self.listener.close()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            if not self.up.is_set():
                client.close()
                continue
            kind, address = self.target
            server = socket.socket(socket.AF_UNIX if kind == "unix" else socket.AF_INET)
            server.connect(address)
            self.connections += [client, server]
            for a, b in ((client, server), (server, client)):
                threading.Thread(target=_pump, args=(a, b), daemon=True).start()


def _pump(source: socket.socket, sink: socket.socket) -> None:
    try:
        while data := source.recv(65536):
            sink.sendall(data)
    except OSError:
        pass
    finally:
        for s in (source, sink):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass


@pytest.fixture
def proxy(postgres_url):
    forwarder = Proxy(postgres_url)
    yield forwarder
    forwarder.close()
