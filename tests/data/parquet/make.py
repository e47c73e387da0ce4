#!/usr/bin/env python3
"""Writes the Parquet fixtures of tests/parquet_cli.rs (pyarrow 26.0.1: pip install pyarrow).

Each file is a CSV of the repository turned into Parquet with some columns stored as types a
CSV cannot hold (DECIMAL, dictionary, list, struct, binary, ...), plus corrupt files. Run from
the repository root:  python3 tests/data/parquet/make.py
"""
import csv
import decimal
import os
import pyarrow as pa
import pyarrow.parquet as pq

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))


def rows(path):
    with open(os.path.join(ROOT, path), newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def dec(values, precision, scale):
    q = decimal.Decimal(1).scaleb(-scale)
    return pa.array(
        [None if v in ("", None) else decimal.Decimal(v).quantize(q) for v in values],
        pa.decimal128(precision, scale),
    )


def write(name, table):
    pq.write_table(table, os.path.join(HERE, name))


# The example timer log with its number columns as DECIMAL (timing cells that are not numbers
# become nulls, as a typed store would hold them).
log = rows("datasets/example_timer_log.csv")


def number_or_none(v):
    try:
        float(v)
        return v
    except ValueError:
        return None


col = lambda k: [r[k] for r in log]
write(
    "log_decimal.parquet",
    pa.table(
        {
            "shot_id": pa.array(col("shot_id")),
            "charge_g": dec(col("charge_g"), 6, 1),
            "nose": pa.array(col("nose")),
            "material": pa.array(col("material")),
            "mass_g": dec(col("mass_g"), 7, 2),
            "diameter_mm": dec(col("diameter_mm"), 6, 2),
            "spacing_m": dec([number_or_none(v) for v in col("spacing_m")], 9, 4),
            "interval_us": dec([number_or_none(v) for v in col("interval_us")], 12, 3),
            "screen_to_target_m": dec(col("screen_to_target_m"), 6, 3),
            "obliquity_deg": pa.array([float(v) for v in col("obliquity_deg")]),
            "outcome": pa.array(col("outcome")),
        }
    ),
)
# The same log as plain doubles: the reference the DECIMAL file must reproduce.
write(
    "log_double.parquet",
    pa.table(
        {
            "shot_id": pa.array(col("shot_id")),
            "charge_g": pa.array([float(v) for v in col("charge_g")]),
            "nose": pa.array(col("nose")),
            "material": pa.array(col("material")),
            "mass_g": pa.array([float(v) for v in col("mass_g")]),
            "diameter_mm": pa.array([float(v) for v in col("diameter_mm")]),
            "spacing_m": pa.array(
                [None if number_or_none(v) is None else float(v) for v in col("spacing_m")]
            ),
            "interval_us": pa.array(
                [None if number_or_none(v) is None else float(v) for v in col("interval_us")]
            ),
            "screen_to_target_m": pa.array([float(v) for v in col("screen_to_target_m")]),
            "obliquity_deg": pa.array([float(v) for v in col("obliquity_deg")]),
            "outcome": pa.array(col("outcome")),
        }
    ),
)
small = {
    "shot_id": pa.array(["A", "B"]),
    "spacing_m": pa.array([1.0, 1.0]),
    "interval_us": pa.array([1250.0, 1000.0]),
}
# A log whose nose column is a list, one whose material is a struct, one whose outcome is
# dictionary-encoded (categorical), one whose shot id is raw bytes.
write("log_list.parquet", pa.table({**small, "nose": pa.array([["ogive"], ["flat"]])}))
write(
    "log_struct.parquet",
    pa.table({**small, "material": pa.array([{"name": "steel"}, {"name": "steel"}])}),
)
write(
    "log_dictionary.parquet",
    pa.table({**small, "outcome": pa.array(["ricochet", "embed"]).dictionary_encode()}),
)
write(
    "log_binary.parquet",
    pa.table({**{k: v for k, v in small.items() if k != "shot_id"}, "shot_id": pa.array([b"A", b"B"])}),
)
# An unused list column next to a good log is never decoded: the log reads.
write("log_unused_list.parquet", pa.table({**small, "tags": pa.array([["a"], []])}))

# Table 6 of the paper with the response as DECIMAL(5, 1) and the velocity as DECIMAL(6, 0).
t6 = rows("datasets/paper_table6_l9.csv")
write(
    "table6_decimal.parquet",
    pa.table(
        {
            "nose": pa.array([r["nose"] for r in t6]),
            "material": pa.array([r["material"] for r in t6]),
            "velocity_m_s": dec([r["velocity_m_s"] for r in t6], 6, 0),
            "ricochet_angle_deg": dec([r["ricochet_angle_deg"] for r in t6], 5, 1),
        }
    ),
)
write(
    "table6_struct.parquet",
    pa.table(
        {
            "nose": pa.array([{"n": r["nose"]} for r in t6]),
            "material": pa.array([r["material"] for r in t6]),
            "velocity_m_s": pa.array([int(r["velocity_m_s"]) for r in t6]),
            "ricochet_angle_deg": pa.array([float(r["ricochet_angle_deg"]) for r in t6]),
        }
    ),
)
t7 = rows("datasets/paper_table7_angle_vs_velocity.csv")
write(
    "table7_decimal.parquet",
    pa.table(
        {
            "velocity_m_s": dec([r["velocity_m_s"] for r in t7], 6, 0),
            "ricochet_angle_deg": dec([r["ricochet_angle_deg"] for r in t7], 5, 1),
        }
    ),
)

# Shot outcomes with the obliquity as DECIMAL(4, 1).
shots = rows("tests/data/shots_binary.csv")
write(
    "shots_decimal.parquet",
    pa.table(
        {
            "shot_id": pa.array([r["shot_id"] for r in shots]),
            "nose": pa.array([r["nose"] for r in shots]),
            "material": pa.array([r["material"] for r in shots]),
            "obliquity_deg": dec([r["obliquity_deg"] for r in shots], 4, 1),
            "outcome": pa.array([r["outcome"] for r in shots]),
        }
    ),
)
write(
    "shots_map.parquet",
    pa.table(
        {
            "shot_id": pa.array([r["shot_id"] for r in shots]),
            "nose": pa.array([r["nose"] for r in shots]),
            "obliquity_deg": pa.array([float(r["obliquity_deg"]) for r in shots]),
            "outcome": pa.array(
                [[("word", r["outcome"])] for r in shots], pa.map_(pa.string(), pa.string())
            ),
        }
    ),
)

# Corrupt files: the good DECIMAL log cut in half, its footer overwritten, bytes flipped in its
# data pages, and text with a Parquet name.
good = open(os.path.join(HERE, "log_double.parquet"), "rb").read()
open(os.path.join(HERE, "corrupt_truncated.parquet"), "wb").write(good[: len(good) // 2])
footer = bytearray(good)
footer[-12:-4] = b"\xff" * 8
open(os.path.join(HERE, "corrupt_footer.parquet"), "wb").write(bytes(footer))
pages = bytearray(good)
for i in range(8, len(good) // 2, 7):
    pages[i] ^= 0x5A
open(os.path.join(HERE, "corrupt_pages.parquet"), "wb").write(bytes(pages))
open(os.path.join(HERE, "not_parquet.parquet"), "wb").write(b"shot_id,spacing_m\nA,1\n")
