"""The atoms accept and refuse what their names say; the two port kinds differ only at 0."""

from __future__ import annotations

import pytest

from bento_common.validation import LISTEN_PORT, NON_NEGATIVE, PORT, POSITIVE, POSITIVE_INT, section, validate


@pytest.mark.parametrize(("atom", "good", "bad"), [
    (POSITIVE, 0.001, 0), (NON_NEGATIVE, 0, -0.001), (POSITIVE_INT, 1, 0), (PORT, 65535, 65536),
])
def test_each_atom_accepts_and_refuses(atom, good, bad):
    schema = section({"value": atom})
    assert validate({"value": good}, schema) == []
    assert len(validate({"value": bad}, schema)) == 1


def test_a_server_may_listen_on_port_0_a_client_may_not_connect_to_it():
    schema = section({"listen": LISTEN_PORT, "connect": PORT})
    assert validate({"listen": 0, "connect": 0}, schema) == [
        "connect: 0 is not a TCP port number (1-65535)"]
    assert validate({"listen": -1, "connect": 1}, schema) == [
        "listen: -1 is not a TCP port number (0-65535, 0 = any free port)"]


def test_a_section_requires_all_but_its_optional_keys_and_nothing_else():
    schema = section({"rate": POSITIVE, "name": {"type": "string"}}, optional=("name",))
    assert validate({"rate": 1.0}, schema) == []
    assert validate({"name": "a", "extra": 1}, schema) == ["extra: unknown key", "rate: missing"]
