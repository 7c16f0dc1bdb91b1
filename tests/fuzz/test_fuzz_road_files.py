"""Fuzzing of the road readers: mutated TOML chains, CSV station tables and OpenDRIVE files either give a
road map that packs with finite tables, or raise InputError."""

import copy
import math
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fuzzing import (
    NUMBERS,
    STRINGS,
    damaged_bytes,
    dump_toml,
    mutate_tree,
    mutation_loop,
    random_text,
    record,
    report,
    time_bound,
)

from vdlab.errors import InputError
from vdlab.io.road_files import CSV_COLUMNS, read_road
from vdlab.params.vehicle import library_path
from vdlab.road import RoadMap

ROADS = sorted((library_path() / "roads").glob("*.toml"))
BASES = [tomllib.loads(p.read_text()) for p in ROADS]
BASES.append({"road": {"ds": 0.5}, "segment": [{"type": "straight", "length": 100}],
              "profile": [{"type": "bump", "start": 40, "length": 0.5, "height": 0.05},
                          {"type": "iso8608", "road_class": "C", "length": 100, "seed": 1},
                          {"type": "pothole", "start": 10, "length": 1, "depth": 0.05},
                          {"type": "sine", "start": 0, "length": 20, "wavelength": 5, "amplitude": 0.01}]})
KEYS = ["type", "length", "radius", "angle", "grade", "bank", "bank_end", "friction", "friction_left", "ds",
        "curvature_start", "radius_end", "direction", "start", "heading", "road_class", "seed", "band", "track"]
CIRCLE = [(50 * math.sin(a / 20), 50 * (1 - math.cos(a / 20))) for a in range(40)]
CSV_BASE = "x,y,z,bank,friction\n" + "".join(f"{x:.4f},{y:.4f},{0.01 * k:.3f},0.02,0.9\n"
                                            for k, (x, y) in enumerate(CIRCLE))

XODR_BASE = (
    '<OpenDRIVE><header/><road id="1" length="131"><planView>'
    '<geometry s="0" x="0" y="0" hdg="0.1" length="20"><line/></geometry>'
    '<geometry s="20" x="19.9" y="2.0" hdg="0.1" length="30"><arc curvature="0.02"/></geometry>'
    '<geometry s="50" x="48.5" y="10.6" hdg="0.7" length="30"><spiral curvStart="0.02" curvEnd="-0.01"/></geometry>'
    '<geometry s="80" x="70" y="30" hdg="0.85" length="21"><poly3 a="0" b="0" c="0.001" d="0"/></geometry>'
    '<geometry s="101" x="83" y="46" hdg="0.9" length="30"><paramPoly3 aU="0" bU="30" cU="0" dU="0" aV="0" '
    'bV="0" cV="1" dV="0" pRange="normalized"/></geometry></planView>'
    '<elevationProfile><elevation s="0" a="1" b="0.02" c="0" d="0"/><elevation s="60" a="2.2" b="0.02" '
    'c="-1e-4" d="0"/></elevationProfile><lateralProfile><superelevation s="0" a="0" b="0.001" c="0" d="0"/>'
    '</lateralProfile><lanes><laneOffset s="0" a="0.2" b="0" c="0" d="0"/><laneSection s="0">'
    '<left><lane id="1"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></left><center><lane id="0"/>'
    '</center><right><lane id="-1"><width sOffset="0" a="3.25" b="0.001" c="0" d="0"/></lane><lane id="-2">'
    '<width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes></road></OpenDRIVE>')


def _mutate_xodr(rng) -> tuple[str, list[str]]:
    root = ET.fromstring(XODR_BASE)
    elements = list(root.iter())
    done = []
    for _ in range(rng.randint(1, 3)):
        element = rng.choice(elements)
        op = rng.random()
        if op < 0.6 and element.attrib:
            key = rng.choice(sorted(element.attrib))
            value = rng.choice([repr(rng.choice(NUMBERS)), rng.choice(STRINGS), random_text(rng)])
            element.set(key, value)
            done.append(f"<{element.tag}> {key}={value!r}"[:80])
        elif op < 0.75 and element.attrib:
            key = rng.choice(sorted(element.attrib))
            del element.attrib[key]
            done.append(f"<{element.tag}> without {key}")
        elif op < 0.85:
            element.tag = rng.choice(["line", "arc", "spiral", "poly3", "paramPoly3", "geometry", "road", "lane",
                                      "laneSection", "width", "x"])
            done.append(f"tag {element.tag}")
        else:
            for parent in root.iter():
                if element in list(parent):
                    parent.append(copy.deepcopy(element))
                    done.append(f"<{element.tag}> twice")
                    break
    return ET.tostring(root, encoding="unicode"), done


# absurd numbers give numpy warnings on their way to an InputError
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def usable(road) -> None:
    assert isinstance(road, RoadMap)
    header, stations, tracks = road.pack()
    assert np.all(np.isfinite(header)) and np.all(np.isfinite(stations)) and np.all(np.isfinite(tracks))


def _mutate_csv(rng) -> tuple[str, list[str]]:
    rows = [line.split(",") for line in CSV_BASE.strip().split("\n")]
    done = []
    for _ in range(rng.randint(1, 3)):
        r = rng.randrange(len(rows))
        op = rng.random()
        if op < 0.5:
            c = rng.randrange(len(rows[r]))
            rows[r][c] = rng.choice([repr(rng.choice(NUMBERS)), rng.choice(STRINGS), random_text(rng),
                                     rows[r][c] + "0", "-" + rows[r][c]])
            done.append(f"cell {r + 1},{c + 1} = {rows[r][c]!r}"[:80])
        elif op < 0.65 and r > 0:
            rows.insert(r, list(rows[r]))  # a repeated station
            done.append(f"row {r + 1} twice")
        elif op < 0.75:
            del rows[r]
            done.append(f"row {r + 1} deleted")
        elif op < 0.85:
            rows[0][rng.randrange(len(rows[0]))] = rng.choice(list(CSV_COLUMNS) + ["x", "slop", ""])
            done.append(f"header {rows[0]}")
        else:
            rows[r].append(rng.choice(["1", ""]))
            done.append(f"row {r + 1} one cell more")
    return "\n".join(",".join(row) for row in rows) + "\n", done


def test_mutated_road_files_give_a_road_or_input_error(tmp_path):
    for k, rng in mutation_loop("road_files"):
        kwargs = {}
        pick = rng.random()
        if pick < 0.25:
            text, done = _mutate_csv(rng)
            name = f"road{k % 8}.csv"
        elif pick < 0.5:
            text, done = _mutate_xodr(rng)
            name = f"road{k % 8}.xodr"
            kwargs = {"lane": rng.choice([None, 1, -1, -2])}
            done.append(f"lane={kwargs['lane']}")
        else:
            tree, done = mutate_tree(rng, rng.choice(BASES), extra_keys=KEYS)
            text = dump_toml(tree)
            if text is None:
                continue
            name = f"road{k % 8}.toml"
        data = damaged_bytes(rng, text, done, 0.15)
        path = tmp_path / name
        path.write_bytes(data)
        try:
            with time_bound():
                usable(read_road(path, **kwargs))
        except InputError:
            record("road_files", "InputError")
            continue
        except Exception as exc:  # noqa: BLE001 - the property: nothing but InputError
            pytest.fail(report(text, done, exc))
        record("road_files", "read and packed")
