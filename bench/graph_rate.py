#!/usr/bin/env python3
"""Prints a graph's control rate (Hz): its scenario's rate_hz, else the robot's thesis rate as
`pkmctl robots` gives it. Usage: graph_rate.py GRAPH.pbtxt PKMCTL (for the bench scripts)."""
import os
import re
import subprocess
import sys

graph, pkmctl = sys.argv[1], sys.argv[2]
g = open(graph).read()
scenario = os.path.join(os.path.dirname(graph), re.search(r'scenario_file:\s*"([^"]+)"', g).group(1))
s = open(scenario).read()
m = re.search(r'^rate_hz:\s*([0-9.]+)', s, re.M)
if m:
    print(m.group(1))
    sys.exit()
robot = re.search(r'^robot:\s*"([^"]+)"', s, re.M).group(1)
out = subprocess.run([pkmctl, "robots"], capture_output=True, text=True).stdout
print(re.search(r'^' + robot + r':.*control rate ([0-9.]+) Hz', out, re.M).group(1))
