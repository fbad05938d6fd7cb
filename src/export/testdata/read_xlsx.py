#!/usr/bin/env python3
"""Reads .xlsx files with openpyxl (an independent reader) and prints them as
JSON: {"FILE": [{"column": value, ...}, ...]}, one object per data row, the
first row being the header. Exit 2 when openpyxl is missing."""
import json
import sys

try:
    import openpyxl
except ImportError:
    print("openpyxl is not installed (Debian: python3-openpyxl)", file=sys.stderr)
    sys.exit(2)

out = {}
for path in sys.argv[1:]:
    wb = openpyxl.load_workbook(path, read_only=True)
    rows = list(wb.worksheets[0].iter_rows(values_only=True))
    header = list(rows[0]) if rows else []
    out[path] = [
        {h: v for h, v in zip(header, r) if v is not None} for r in rows[1:]
    ]
json.dump(out, sys.stdout)
