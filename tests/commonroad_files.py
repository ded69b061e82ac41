"""CommonRoad files the tests make from the shipped ones."""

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
