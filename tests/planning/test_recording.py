"""escs's CommonRoad XML reader, held to commonroad-io's objects bit for bit."""

from __future__ import annotations

import copy
import math
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip(
    "commonroad_dc", reason="install the 'commonroad' extra: pip install -e '.[test]'"
)

import escs.planning.commonroad as cr
from commonroad_files import CIRCLE, RECTANGLE, lanelet, moving, parked, state, write
from escs import InputError
from escs.planning import recording

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "examples" / "commonroad").glob("*.xml"))


def plain(value: Any) -> Any:
    """Records as nested tuples; arrays by their shape and bytes.

    An obstacle's occupancies are compared as :meth:`Recorded.occupancy`
    gives them (the reader leaves a rectangle's trajectory's to be moved).
    """
    if isinstance(value, np.ndarray):
        return ("array", value.shape, value.tobytes())
    if isinstance(value, list | tuple):
        return tuple(plain(v) for v in value)
    if isinstance(value, dict):
        return tuple((k, plain(v)) for k, v in value.items())
    if isinstance(value, recording.Recorded):
        count = len(value.trajectory or value.occupancies or ())
        times = [o.time for o in value.occupancies or ()] or None
        return (
            *(plain(getattr(value, f.name)) for f in fields(value) if f.name != "occupancies"),
            plain([value.occupancy(k) for k in range(count)] if value.predicted else None),
            times if value.trajectory is None else None,
        )
    if isinstance(value, recording.Polygon):
        return ("polygon", plain(value.vertices))  # its points are the file's, or none
    if hasattr(value, "__dataclass_fields__"):
        return (type(value).__name__, *(plain(getattr(value, f.name)) for f in fields(value)))
    return value


def root_of(data: bytes) -> Any:
    """The root element the survey of the bytes builds."""
    return cr._Survey("t.xml").feed(data)


def read_both(data: bytes) -> tuple[recording.Recording | None, recording.Recording]:
    """The XML reader's records, and those of commonroad-io's objects."""
    fast = recording.read_xml(root_of(data), cr._scenario_name)
    slow = recording.from_commonroad(*cr._read(cr._commonroad(), data, "t.xml"))
    return fast, slow


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_every_shipped_file_reads_as_commonroad_io_reads_it(path):
    fast, slow = read_both(path.read_bytes())
    assert fast is not None, "the shipped files are read without commonroad-io"
    assert plain(fast) == plain(slow)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_generated_files_read_as_commonroad_io_reads_them(tmp_path, seed):
    path = cr.synthetic_scenario(tmp_path / "s.xml", moving=30, seed=seed)
    fast, slow = read_both(path.read_bytes())
    assert fast is not None
    assert plain(fast) == plain(slow)


def test_a_protobuf_file_as_xml_reads_as_commonroad_io_reads_it(tmp_path):
    from commonroad_files import as_protobuf

    pb = as_protobuf(SCENARIOS[0], tmp_path / "s.pb")
    xml = cr._protobuf_as_xml(pb.read_bytes(), "s.pb")
    fast, slow = read_both(xml)
    assert fast is not None
    assert plain(fast) == plain(slow)


def elements(root: Any) -> list[tuple[Any, ...]]:
    return [(e.tag, e.attrib, e.text, e.tail, len(e)) for e in root.iter()]


ODD = (
    '<?xml version="1.0"?>\n<!-- a comment --><commonRoad timeStepSize="0.1" a="1">'
    "<lanelet id='1'>t<!-- c -->ext<?pi x?> more<![CDATA[ <cdata> ]]>&amp;&#65;</lanelet>"
    '<x:e xmlns:x="urn:x" x:b="2"><x:f/></x:e><g xmlns="urn:y"><h>1</h></g></commonRoad>'
)


@pytest.mark.parametrize("data", [*(p.read_bytes() for p in SCENARIOS), ODD.encode()])
def test_the_survey_builds_the_tree_elementtree_parses(data):
    from xml.etree import ElementTree

    assert elements(root_of(data)) == elements(ElementTree.fromstring(data))


POLYGON = (
    "<polygon><point><x>0</x><y>0</y></point><point><x>2</x><y>0</y></point>"
    "<point><x>2</x><y>1</y></point></polygon>"  # counter-clockwise, open
)
TURNED = (
    "<rectangle><length>2</length><width>1</width><orientation>0.5</orientation>"
    "<center><x>0.5</x><y>-0.25</y></center></rectangle>"
)

ACCEPTED = {
    "moving circles": moving(7, 30.0, 2.0, 5, CIRCLE, "pedestrian"),
    "a moving polygon": moving(7, 30.0, 2.0, 5, POLYGON, "car"),
    "a moving group": moving(7, 30.0, 2.0, 5, TURNED + CIRCLE, "truck"),
    "a turned polygon standing": (
        f'<staticObstacle id="7"><type>pillar</type><shape>{POLYGON}</shape>'
        + state(0, 30.0, 2.0, heading="0.7", tag="initialState")
        + "</staticObstacle>\n"
    ),
    "a heading beyond a turn": moving(7, 30.0, 2.0, 3, TURNED, "car").replace(
        "<exact>0.0</exact></orientation>", "<exact>-13.5</exact></orientation>"
    ),
    "occupancies of intervals, phantom and environment obstacles": (
        f'<dynamicObstacle id="8"><type>car</type><shape>{RECTANGLE}</shape>'
        + state(0, 40.0, 10.0, tag="initialState")
        + f"<occupancySet><occupancy><shape>{TURNED}{POLYGON}</shape><time><intervalStart>1"
        "</intervalStart><intervalEnd>3</intervalEnd></time></occupancy></occupancySet>"
        "</dynamicObstacle>\n"
        f'<environmentObstacle id="9"><type>building</type><shape>{POLYGON}</shape>'
        "</environmentObstacle>\n"
        f'<phantomObstacle id="10"><occupancySet><occupancy><shape>{POLYGON}</shape><time>'
        "<exact>2</exact></time></occupancy></occupancySet></phantomObstacle>\n"
        '<phantomObstacle id="11"></phantomObstacle>\n'
    ),
    "comments and instructions within numbers": parked(7, 30.0, 2.0).replace(
        "<x>30.0</x>", "<x>3<!-- a comment -->0.<?pi x?>5</x>"
    ),
    "an initial state without a velocity": parked(7, 30.0, 2.0).replace(
        "<velocity><exact>1.0</exact></velocity>", ""
    ),
    "a velocity interval": moving(7, 30.0, 2.0, 3).replace(
        "<velocity><exact>1.0</exact></velocity>",
        "<velocity><intervalStart>1</intervalStart><intervalEnd>2</intervalEnd></velocity>",
    ),
    "a standing dynamic obstacle": moving(7, 30.0, 2.0, 3).split("<trajectory>")[0]
    + "</dynamicObstacle>\n",
}


@pytest.mark.parametrize("body", ACCEPTED.values(), ids=ACCEPTED.keys())
def test_what_the_reader_reads_it_reads_as_commonroad_io(tmp_path, body):
    path = write(tmp_path, lanelet() + body + moving(5, 60.0, -2.0, 20))
    fast, slow = read_both(path.read_bytes())
    assert fast is not None
    assert plain(fast) == plain(slow)


DECLINED = {
    "an uncertain position": parked(7, 30.0, 2.0).replace(
        "<point><x>30.0</x><y>2.0</y></point>",
        "<rectangle><length>1</length><width>1</width><center><x>30</x><y>2</y></center>"
        "</rectangle>",
    ),
    "an uncertain orientation": parked(7, 30.0, 2.0).replace(
        "<orientation><exact>0.0</exact></orientation>",
        "<orientation><intervalStart>0</intervalStart><intervalEnd>0.1</intervalEnd>"
        "</orientation>",
    ),
    "an initial state commonroad-io fills": parked(7, 30.0, 2.0).replace(
        "<time><exact>0</exact></time>", ""
    ),
    "a rectangle of no width": parked(7, 30.0, 2.0).replace(
        "<width>1.8</width>", "<width>0</width>"
    ),
}


@pytest.mark.parametrize("body", DECLINED.values(), ids=DECLINED.keys())
def test_what_the_reader_leaves_commonroad_io_reads(tmp_path, body):
    path = write(tmp_path, lanelet() + body + moving(5, 60.0, -2.0, 20))
    assert recording.read_xml(root_of(path.read_bytes()), cr._scenario_name) is None
    document = cr.read_commonroad(path)  # commonroad-io reads it, once
    assert document._read
    assert [o.label for o in document.records.obstacles] == [7, 5]


# Found by a review (helper-23): each read by commonroad-io as before, or planned alike.
INCOMING = (
    '<intersection id="300"><incoming id="100"><incomingLanelet ref="100"/></incoming>'
    "</intersection>\n"
)
LEFT_AS_BEFORE = {
    "a z in a trajectory": moving(7, 30.0, 2.0, 3).replace(
        "<y>2.0</y></point></position><orientation><exact>0.0</exact></orientation><time><exact>2",
        "<y>2.0</y><z>0</z></point></position><orientation><exact>0.0</exact></orientation>"
        "<time><exact>2",
    ),
    "a field commonroad-io reads by another name": moving(7, 30.0, 2.0, 3).replace(
        "<velocity>", "<curvatureRate><exact>0</exact></curvatureRate><velocity>"
    ),
    "ids equal as numbers": parked(7, 30.0, 2.0)
    + parked(7, 40.0, 2.0).replace('id="7"', 'id="07"'),
    "an intersection's incoming with a lanelet's id": INCOMING,
    "a group turned beyond a turn": parked(7, 30.0, 2.0)
    .replace(RECTANGLE, RECTANGLE + CIRCLE)
    .replace("<exact>0.0</exact></orientation>", "<exact>7.0</exact></orientation>"),
    "an interval that ends before it starts": moving(7, 30.0, 2.0, 3).replace(
        "<velocity><exact>1.0</exact></velocity></state>",
        "<velocity><intervalStart>2</intervalStart><intervalEnd>1</intervalEnd></velocity>"
        "</state>",
    ),
}


@pytest.mark.parametrize("body", LEFT_AS_BEFORE.values(), ids=LEFT_AS_BEFORE.keys())
def test_what_commonroad_io_reads_its_own_way_it_reads(tmp_path, body):
    path = write(tmp_path, lanelet() + body + moving(5, 60.0, -2.0, 20))
    data = path.read_bytes()
    assert recording.read_xml(root_of(data), cr._scenario_name) is None

    def outcome(read: Any) -> Any:
        try:
            return plain(read())
        except InputError as error:
            return str(error)

    expected = outcome(
        lambda: recording.from_commonroad(*cr._read(cr._commonroad(), data, "t.xml"))
    )
    assert outcome(lambda: cr.read_commonroad(path).records) == expected


def test_occupancies_commonroad_io_cannot_make_refuse_only_the_situations_with_them(tmp_path):
    # A polygon turned beyond a turn at its states: commonroad-io fails when asked for its
    # occupancies; a situation without it plans, one with it is refused in one line.
    polygon = moving(8, 40.0, 2.0, 3, POLYGON).replace(
        "<exact>0.0</exact></orientation><time><exact>1",
        "<exact>7.0</exact></orientation><time><exact>1",
    )
    path = write(tmp_path, lanelet() + polygon + moving(5, 60.0, -2.0, 20))
    document = cr.read_commonroad(path)
    assert document._read  # commonroad-io read it
    cr.situation_of(document, ego=8, at=0)  # without obstacle 8
    with pytest.raises(InputError, match=r"^Invalid obstacle 8 in t\.xml: occupancies: "):
        cr.situation_of(document, ego=5, at=0)


def test_parts_escs_does_not_read_are_commonroad_io_s_to_refuse_when_asked(tmp_path):
    goal = (
        "<goalState><time><exact>5</exact></time><velocity><exact>fast</exact></velocity>"
        "</goalState>"
    )
    path = write(tmp_path, lanelet() + moving(5, 60.0, -2.0, 20))
    path.write_text(path.read_text().replace("<goalState>", goal + "<goalState>"))
    document = cr.read_commonroad(path)  # what a situation is made of is read
    cr.situation_of(document)
    with pytest.raises(InputError, match=r"^Invalid scenario t\.xml: ") as first:
        _ = document.commonroad
    with pytest.raises(InputError, match=r"^Invalid scenario t\.xml: ") as again:
        _ = document.problems  # said again, not read again
    assert again.value is not first.value  # anew: no traceback kept growing
    assert str(again.value) == str(first.value)


REFUSED = {
    "a z": parked(7, 30.0, 2.0).replace("<y>2.0</y>", "<y>2.0</y><z>0.0</z>"),
    "states of different fields": moving(7, 30.0, 2.0, 3).replace(
        "<velocity><exact>1.0</exact></velocity></state>", "</state>", 1
    ),
    "a state's value that is none": moving(7, 30.0, 2.0, 3).replace(
        "<velocity>", "<steeringAngle><exactly>0.1</exactly></steeringAngle><velocity>"
    ),
    "an id twice": parked(7, 30.0, 2.0) + parked(7, 40.0, 2.0),
    "a state's field on a property of commonroad-io's state": moving(7, 30.0, 2.0, 3).replace(
        "<velocity>", "<attributes><exact>0.5</exact></attributes><velocity>"
    ),
    "a lanelet's id below 0": lanelet(ident=-3, y=5.25),
    "an unknown type": parked(7, 30.0, 2.0).replace("parkedVehicle", "spaceship"),
}


@pytest.mark.parametrize("body", REFUSED.values(), ids=REFUSED.keys())
def test_what_commonroad_io_refuses_is_refused_in_its_words(tmp_path, body):
    path = write(tmp_path, lanelet() + body)
    data = path.read_bytes()
    assert recording.read_xml(root_of(data), cr._scenario_name) is None
    with pytest.raises(InputError, match=r"^Invalid scenario t\.xml: ") as expected:
        cr._read(cr._commonroad(), data, "t.xml")
    with pytest.raises(InputError) as refused:
        cr.read_commonroad(path)
    assert str(refused.value) == str(expected.value)


def test_commonroad_io_reads_a_file_only_when_its_objects_are_asked_for():
    document = cr.read_commonroad(SCENARIOS[0])
    road = cr.situation_of(document, planning_problem=document.planning_problems[0])
    assert not document._read
    assert {int(o.obstacle_id) for o in road.commonroad.obstacles} == {
        o.label for o in document.records.obstacles
    }
    assert document._read
    assert road.problems is document.problems
    assert road.commonroad.scenario_id is document.commonroad.scenario_id  # read once


def test_a_file_commonroad_io_cannot_read_says_so_when_its_objects_are_asked_for(
    tmp_path, monkeypatch
):
    path = write(tmp_path, lanelet() + parked(7, 30.0, 2.0))
    document = cr.read_commonroad(path)
    refusal = cr._unreadable("t.xml", ValueError("no"))

    def refuse(*_: Any) -> Any:
        raise refusal

    monkeypatch.setattr(cr, "_read", refuse)
    with pytest.raises(InputError, match=r"^Invalid scenario t\.xml: .*\(no\)\.$"):
        _ = document.commonroad


def rotated_polygons(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    rings = []
    for size in rng.integers(3, 9, 40):
        angles = np.sort(rng.uniform(0, 2 * np.pi, size))
        ring = np.stack([np.cos(angles), np.sin(angles)], -1) * rng.uniform(0.5, 5) + rng.uniform(
            -50, 50, 2
        )
        if rng.random() < 0.5:
            ring = ring[::-1]  # clockwise
        if rng.random() < 0.5:
            ring = np.vstack([ring, ring[:1]])  # closed
        rings.append(ring)
    rings.append(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))  # no area
    rings.append(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]))
    return rings


@pytest.mark.parametrize("seed", [0, 1])
def test_polygons_are_closed_and_clockwise_as_commonroad_io_keeps_them(seed):
    from commonroad.geometry.shape import Polygon

    rings = rotated_polygons(seed)
    for ring, oriented in zip(rings, recording.clockwise(rings), strict=True):
        assert oriented.tobytes() == np.asarray(Polygon(ring).vertices).tobytes()


def test_a_ring_of_two_points_is_refused_as_shapely_refuses_it():
    with pytest.raises(ValueError, match=r"(?i)linearring"):
        recording.clockwise([np.array([[0.0, 0.0], [1.0, 0.0]])])


@pytest.mark.parametrize("heading", [0.0, 0.4, -2.0, 6.5, -13.0, 40.0])
def test_a_shape_moved_to_a_state_is_commonroad_io_s(heading):
    from commonroad.geometry.shape import Circle, Polygon, Rectangle

    to = recording.State(time=3, position=(12.5, -3.25), orientation=heading, velocity=None)
    where = np.array(to.position)
    box = Rectangle(4.5, 1.8, np.array([0.5, -0.25]), 0.3)
    mine = recording.moved(recording.Rectangle(4.5, 1.8, (0.5, -0.25), 0.3), to)
    theirs = box.rotate_translate_local(where, heading)
    assert mine == recording.Rectangle(
        theirs.length, theirs.width, tuple(theirs.center), theirs.orientation
    )
    assert recording.vertices(mine).tobytes() == theirs.vertices.tobytes()
    disc = recording.moved(recording.Circle(0.3, (1.0, 2.0)), to)
    assert disc.center == tuple(Circle(0.3, np.array([1.0, 2.0])).rotate_translate_local(
        where, heading
    ).center)  # fmt: skip
    if abs(heading) <= 2 * math.pi:  # commonroad-io turns polygons within a turn only
        points = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
        polygon = recording.Polygon(recording.clockwise([points])[0], points)
        turned = recording.moved(polygon, to)
        assert isinstance(turned, recording.Polygon)
        expected = Polygon(points).rotate_translate_local(where, heading).vertices
        assert turned.vertices.tobytes() == np.asarray(expected).tobytes()


def test_a_document_and_its_situation_pickle(tmp_path):
    import pickle

    document = cr.read_commonroad(SCENARIOS[0])
    road = cr.situation_of(document, planning_problem=document.planning_problems[0])
    again = pickle.loads(pickle.dumps(road))
    assert again.document == document
    assert plain(again.document.records) == plain(document.records)
    assert again.scenario == road.scenario


# The survey's bulk check (_cleared) against its stream (_Survey.feed): what the bulk check
# clears, the stream clears too, with the same tree and version; the stream alone names a
# breach.  Mutations of two small documents: a synthetic one (trajectories, a goal's
# intervals) and one cut from the set-based shipped file (occupancy sets of polygons).

SNIPPETS = [
    "<!DOCTYPE commonRoad>",
    '<!DOCTYPE c [<!ENTITY e "1">]>',
    "&e;",
    "&#65;",
    "&amp;",
    '<x:i xmlns:x="http://www.w3.org/2001/XInclude"/>',
    '<a xmlns:x="http&#58;//www.w3.org/2001/XInclude"/>',
    '<a xmlns="urn:a"><x>1e9</x></a>',
    "<![CDATA[<!DOCTYPE]]>",
    "<!-- <!ENTITY -->",
    "<?pi <!DOCTYPE?>",
    "<time><intervalStart>1</intervalStart><intervalEnd>2</intervalEnd></time>",
    "<orientation><x>600</x></orientation>",
    "<orientation>501</orientation>",
    "<polygon><point><x>0</x></point><polygon><point/></polygon><point/></polygon>",
    "<x>1<!-- c -->e9</x>",
    "\x00",
    'xmlns="<a xmlns:x="http&#58;//www.w3.org/2001/XInclude"/>',
    '<a xmlns:p="urn:a b"/>',
    "<polygon><point/><polygon><point/></polygon><point/></polygon>",
]
TEXTS = [
    "nan", "inf", "-inf", "-1", "0", "1e308", "", " ", "x", "1_0", "\u0661", " 7 ", "+3",
    "5e2", "600", "-600", "1e6", "1.00001e6", "10000000", "10000001", "1" * 21, "0x10",
]  # fmt: skip
TAGS = ["exact", "intervalStart", "time", "orientation", "polygon", "point", "x", "trajectory"]


class _Documents(list):  # type: ignore[type-arg]
    def __repr__(self) -> str:  # Hypothesis prints its arguments
        return f"<{len(self)} small documents>"


@pytest.fixture(scope="module")
def small_documents(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    from xml.etree import ElementTree

    synthetic = cr.synthetic_scenario(tmp_path_factory.mktemp("bulk") / "s.xml", moving=3, seed=1)
    root = ElementTree.fromstring(SCENARIOS[2].read_bytes())  # USA_US101-3_3_S-1
    kept = {"lanelet": 2, "dynamicObstacle": 2, "planningProblem": 1}
    for top in list(root):
        kept[top.tag] = kept.get(top.tag, 0) - 1
        if kept[top.tag] < 0:
            root.remove(top)
    cut = ElementTree.tostring(root, encoding="unicode")
    return _Documents([synthetic.read_text(), cut])


@settings(
    max_examples=100,  # 35 ms each; of 600, 176 were refused, 414 cleared, 10 left to the stream
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(
    st.integers(0, 1),
    st.lists(
        st.tuples(
            st.sampled_from(["text", "tag", "delete", "duplicate", "insert"]),
            st.integers(0, 10**6),
            st.sampled_from(TEXTS),
            st.sampled_from(TAGS),
            st.sampled_from(SNIPPETS),
        ),
        min_size=1,
        max_size=3,
    ),
)
def test_the_bulk_check_clears_only_what_the_stream_clears(small_documents, which, mutations):
    from xml.etree import ElementTree

    root = ElementTree.fromstring(small_documents[which])
    inserts = []
    for action, pick, text, tag, snippet in mutations:
        parents = [(p, c) for p in root.iter() for c in p]
        parent, child = parents[pick % len(parents)]
        if action == "text":
            child.text = text
        elif action == "tag":
            child.tag = tag
        elif action == "delete":
            parent.remove(child)
        elif action == "duplicate":
            twin = copy.deepcopy(child)
            twin.tail = None
            parent.append(twin)
        else:
            child.tail = f"@{len(inserts)}@"  # replaced by the snippet, unescaped, below
            inserts.append(snippet)
    data = ElementTree.tostring(root, encoding="unicode")
    for k, snippet in enumerate(inserts):
        data = data.replace(f"@{k}@", snippet)
    document = data.encode()
    cleared = cr._cleared(document, "t.xml")
    survey = cr._Survey("t.xml")
    try:
        streamed = survey.feed(document)
    except InputError:
        assert cleared is None, "the bulk check cleared what the stream refuses"
        return
    if cleared is not None:
        assert elements(cleared[0]) == elements(streamed)
        assert cleared[1] == survey.version


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.name)
def test_the_shipped_files_are_cleared_in_bulk(path):
    assert cr._cleared(path.read_bytes(), path.name) is not None


def test_a_document_in_utf_16_is_streamed():
    data = SCENARIOS[0].read_text().replace("encoding='UTF-8'", "encoding='UTF-16'")
    assert cr._cleared(data.encode("utf-16"), "t.xml") is None
    assert elements(root_of(data.encode("utf-16"))) == elements(root_of(SCENARIOS[0].read_bytes()))


@pytest.mark.parametrize("encoding", ["ISO-8859-1", "cp500", "latin1"])
def test_a_document_declaring_another_encoding_is_streamed(encoding):
    data = SCENARIOS[0].read_text().replace("encoding='UTF-8'", f"encoding='{encoding}'")
    assert cr._cleared(data.encode("latin-1", "replace"), "t.xml") is None


# Found by review helper-30: documents the bulk check cleared and the stream refuses.
DECOYED = (
    b"<commonRoad timeStepSize='0.1'>xmlns=\"<xi:include xmlns:xi=\"http&#58;//www.w3.org/"
    b'2001/XInclude" href="/etc/passwd" parse="text"/></commonRoad>'
)  # a namespace declaration's value after a decoy "xmlns=" in text, its colon a reference
SPACED = b'<commonRoad timeStepSize="0.1"><a xmlns:p="urn:a\tb"/></commonRoad>'
NESTED = (
    b'<commonRoad timeStepSize="0.1"><polygon><polygon>' + b"<point/>" * 501 + b"</polygon>"
    + b"<point/>" * 500 + b"</polygon></commonRoad>"
)  # fmt: skip


@pytest.mark.parametrize("data", [DECOYED, SPACED, NESTED], ids=["decoy", "space", "nested"])
def test_what_only_the_stream_refuses_is_left_to_it(data):
    assert cr._cleared(data, "t.xml") is None
    with pytest.raises(InputError):
        cr._Survey("t.xml").feed(data)
