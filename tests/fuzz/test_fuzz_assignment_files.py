"""Fuzzing of the assignment reader and of the grading of submissions: a mutated assignment file either reads
(and its first student's variant is a valid vehicle) or raises InputError; any submitted text gets a status."""

import tomllib

import pytest
from fuzzing import damaged_bytes, dump_toml, mutate_tree, mutation_loop, random_text, record, report, time_bound

from vdlab.assignments import parse_assignment
from vdlab.assignments.grading import STATUSES, grade_answer
from vdlab.assignments.spec import Question
from vdlab.assignments.variants import Student, make_variant
from vdlab.errors import InputError
from vdlab.params.vehicle import library_path

BASES = [tomllib.loads(p.read_text()) for p in sorted((library_path() / "assignments").glob("*.toml"))]
KEYS = ["assignment", "vehicle", "vary", "inputs", "maneuvers", "questions", "id", "kind", "text", "answer", "unit",
        "tolerance", "points", "partial", "choices", "relative", "factor", "range", "key", "name", "values",
        "changes", "editable", "shown", "base", "digits", "credit", "theory.max_speed", "sim.step.final_roll"]

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def test_mutated_assignment_files_read_or_raise_input_error(tmp_path):
    parse_assignment(BASES[0])  # imports and first validations outside the campaign's budget
    for k, rng in mutation_loop("assignment_files"):
        tree, done = mutate_tree(rng, rng.choice(BASES), extra_keys=KEYS)
        text = dump_toml(tree)
        if text is None:
            continue
        data = damaged_bytes(rng, text, done, 0.1)
        try:
            with time_bound():
                raw = tomllib.loads(data.decode("utf-8", "replace"))
                a = parse_assignment(raw, base_dir=tmp_path)
                make_variant(a, Student("s1"))
        except (InputError, tomllib.TOMLDecodeError):
            record("assignment_files", "InputError")
            continue
        except Exception as exc:  # noqa: BLE001 - the property: nothing but InputError
            pytest.fail(report(text, done, exc))
        record("assignment_files", "read, variant made")


QUESTIONS = [Question("v", "numeric", "v", 1.0, None, "km/h", 0.02, True),
             Question("g", "numeric", "g", 1.0, None, "%", 0.5, False),
             Question("c", "choice", "c", 1.0, None, choices=("front", "rear")),
             Question("t", "text", "t")]
SEEDS = ["100 km/h", "27.7 m/s", "49.5 %", "front", "1e5", "-0", "12,5 km/h", "1/0 km/h", "(80 km/h", "9**9**9 s"]


def test_any_submitted_text_gets_a_status_and_never_an_exception():
    for k, rng in mutation_loop("submissions", seed=7):
        base = rng.choice(SEEDS)
        text = random_text(rng) if rng.random() < 0.4 else base[:rng.randrange(len(base) + 1)] + random_text(rng, 3)
        q = rng.choice(QUESTIONS)
        key = {"numeric": 100.0, "choice": "front", "text": None}[q.kind]
        try:
            with time_bound():
                status, credit, message = grade_answer(q, key, text)
        except Exception as exc:  # noqa: BLE001
            pytest.fail(report(text, [q.id], exc))
        assert status in STATUSES and 0.0 <= credit <= 1.0
        record("submissions", status)
