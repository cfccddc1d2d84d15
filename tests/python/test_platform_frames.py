"""Platform_R<n> frames (issue 13, PROTOCOL.md section 5.1) as radsim decodes
them: cantools encodes reference pages from the DBC, radsim.published turns
them into SI parameters with their status."""
from __future__ import annotations

import math

import cantools
import pytest

from radsim.canlog import Frame
from radsim.codec import dbc_path
from radsim.protocol import protocol
from radsim.published import decode_output


@pytest.fixture(scope="module")
def db() -> object:
    return cantools.database.load_file(str(dbc_path(None)))


def _page(db: object, radar: int, page: str, value: float, se: float, status: str,
          counter: int, t_us: int) -> Frame:
    msg = db.get_message_by_name(f"Platform_R{radar}")  # type: ignore[attr-defined]
    data = msg.encode({"Page": page, "Counter": counter, "ParamStatus": status, page: value,
                       page + "StdErr": se})
    return Frame(t_us, "vcan0", msg.frame_id, bytes(data))


def test_protocol_knows_the_platform_family() -> None:
    pr = protocol(None)
    assert pr.platform == {0x210 + n: n for n in range(8)}
    assert pr.param_status_names == {0: "off", 1: "unobservable", 2: "estimated", 3: "zero"}
    assert [pr.platform_pages[k] for k in range(6)] == ["SiteX", "SiteY", "SiteZ", "Pitch",
                                                        "Roll", "Clock"]


def test_pages_decode_to_si_parameters(db: object) -> None:
    frames = [_page(db, 3, "SiteZ", -100.25, 12.5, "Estimated", 7, 1000),
              _page(db, 3, "Pitch", 0.3, 0.015, "Estimated", 7, 1001),
              _page(db, 3, "Clock", 0.0, 1.0, "Unobservable", 7, 1002),
              _page(db, 5, "Roll", 0.0, 0.02, "Zero", 2, 1003)]
    out = decode_output(frames)
    assert out.undecodable == 0 and not out.bias
    got = {(p.radar, p.param): p for p in out.platform}
    assert set(got) == {(3, "site_z"), (3, "pitch"), (3, "clock"), (5, "roll")}
    z = got[(3, "site_z")]
    assert (z.status, z.counter, z.rx_us, z.index) == ("estimated", 7, 1000, 0)
    assert z.value == pytest.approx(-100.25, abs=0.005) and z.std_error == pytest.approx(12.5)
    p = got[(3, "pitch")]
    assert p.value == pytest.approx(math.radians(0.3), abs=math.radians(1e-5))
    assert p.std_error == pytest.approx(math.radians(0.015), abs=math.radians(1e-5))
    assert got[(3, "clock")].status == "unobservable"
    assert got[(5, "roll")].status == "zero"


def test_a_reserved_page_is_undecodable(db: object) -> None:
    msg = db.get_message_by_name("Platform_R1")  # type: ignore[attr-defined]
    good = bytearray(msg.encode({"Page": "SiteX", "Counter": 0, "ParamStatus": "Off",
                                 "SiteX": 0.0, "SiteXStdErr": 0.0}))
    good[0] = (good[0] & 0xF0) | 9  # page 9: not defined
    out = decode_output([Frame(0, "vcan0", msg.frame_id, bytes(good))])
    assert out.platform == [] and out.undecodable == 1
