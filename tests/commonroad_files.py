"""CommonRoad files the tests make: small ones written out, and the shipped ones in other forms."""

from __future__ import annotations

import warnings
from pathlib import Path


def as_protobuf(xml: Path, target: Path) -> Path:
    """``xml`` written by commonroad-io in its protobuf format, to ``target``."""
    from commonroad.common.file_reader import CommonRoadFileReader
    from commonroad.common.file_writer import CommonRoadFileWriter, OverwriteExistingFile
    from commonroad.common.util import FileFormat

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, problems = CommonRoadFileReader(str(xml)).open()
        CommonRoadFileWriter(scenario, problems, file_format=FileFormat.PROTOBUF).write_to_file(
            str(target), OverwriteExistingFile.ALWAYS
        )
    return target


HEAD = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<commonRoad timeStepSize="{dt}" '
    'commonRoadVersion="2020a" author="t" affiliation="t" source="t" '
    'benchmarkID="ZAM_Test-1_1_T-1" date="2020-01-01"><location><geoNameId>0</geoNameId>'
    "<gpsLatitude>0</gpsLatitude><gpsLongitude>0</gpsLongitude></location>"
    "<scenarioTags><highway/></scenarioTags>\n"
)


def lanelet(ident=100, points=2, y=-5.25, x0="-50", x1="250"):
    def bound(tag, at):
        xs = [x0] + [str(-50 + 300 * k / (points - 1)) for k in range(1, points - 1)] + [x1]
        return (
            f"<{tag}>" + "".join(f"<point><x>{x}</x><y>{at}</y></point>" for x in xs) + f"</{tag}>"
        )

    return (
        f'<lanelet id="{ident}">{bound("leftBound", y + 10.5)}{bound("rightBound", y)}</lanelet>\n'
    )


def state(step, x, y, heading="0.0", tag="state"):
    return (
        f"<{tag}><position><point><x>{x}</x><y>{y}</y></point></position>"
        f"<orientation><exact>{heading}</exact></orientation><time><exact>{step}</exact></time>"
        f"<velocity><exact>1.0</exact></velocity></{tag}>"
    )


RECTANGLE = "<rectangle><length>4.5</length><width>1.8</width></rectangle>"
CIRCLE = "<circle><radius>0.3</radius></circle>"


def moving(ident, x, y, steps, shape=RECTANGLE, kind="car", pace=0.1):
    trajectory = "".join(state(k, x + pace * k, y) for k in range(1, steps + 1))
    return (
        f'<dynamicObstacle id="{ident}"><type>{kind}</type><shape>{shape}</shape>'
        f"{state(0, x, y, tag='initialState')}<trajectory>{trajectory}</trajectory>"
        "</dynamicObstacle>\n"
    )


def parked(ident, x, y, length="4.5"):
    return (
        f'<staticObstacle id="{ident}"><type>parkedVehicle</type><shape><rectangle><length>'
        f"{length}</length><width>1.8</width></rectangle></shape>"
        f"{state(0, x, y, tag='initialState')}</staticObstacle>\n"
    )


def planning_problem(ident=1, x="0.0", y="0.0", heading="0.0", speed="20.0"):
    return (
        f'<planningProblem id="{ident}"><initialState><position><point><x>{x}</x><y>{y}</y>'
        f"</point></position><orientation><exact>{heading}</exact></orientation><time><exact>0"
        f"</exact></time><velocity><exact>{speed}</exact></velocity><yawRate><exact>0.0</exact>"
        "</yawRate><slipAngle><exact>0.0</exact></slipAngle></initialState><goalState><time>"
        "<intervalStart>10</intervalStart><intervalEnd>20</intervalEnd></time></goalState>"
        "</planningProblem>\n"
    )


def write(folder, body, name="t.xml", dt="0.1", problem=None):
    text = HEAD.format(dt=dt) + body + (planning_problem() if problem is None else problem)
    path = folder / name
    path.write_text(text + "</commonRoad>\n", encoding="utf-8")
    return path
