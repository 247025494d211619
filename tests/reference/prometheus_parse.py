"""Parses a Prometheus text page from stdin with prometheus_client's parser (the reference
Python client's own); prints one JSON object: each sample's name, labels and value. Exits
non-zero (with the parser's error) if the page is not valid text format."""
import json
import sys

from prometheus_client.parser import text_string_to_metric_families

samples = [
    {"name": s.name, "labels": s.labels, "value": s.value}
    for family in text_string_to_metric_families(sys.stdin.read())
    for s in family.samples
]
json.dump({"samples": samples}, sys.stdout)
