"""The room check reads imports from source and reports what crosses, and an empty room."""

from __future__ import annotations

from bento_common.layout import imported_modules, room_violations, rospy_outside_nodes


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def test_crossing_imports_are_reported_and_relative_ones_are_not(tmp_path):
    core = tmp_path / "pkg"
    write(core / "client" / "codec.py", "import struct\nfrom . import framing\n")
    write(core / "emulator" / "sim.py", "from pkg.client.codec import decode\nimport pkg.clientele\n")
    write(core / "nodes" / "node.py", "import rospy\n")
    write(core / "base.py", "import rospy\n")
    assert imported_modules(str(core / "client" / "codec.py")) == {"struct"}
    assert room_violations(str(core), "client", ["pkg.emulator"]) == []
    assert room_violations(str(core), "emulator", ["pkg.client"]) == [
        "emulator/sim.py: pkg.client.codec", "emulator/sim.py: pkg.client.codec.decode"]
    assert room_violations(str(core), "mapping", ["pkg.client"]) == ["mapping: no modules found"]
    assert rospy_outside_nodes(str(core)) == ["base.py"]
