#!/usr/bin/env python3
"""Write the tissue tables of the scans the project uses (Data/README.md gives the reasoning).

    python3 Data/tissues/make_scan_tables.py [AAL_NAMES]   (default /usr/share/mricron/templates/aal.nii.txt)
"""
import colorsys
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def tissue(label, name, color, c, s, h, elastic=(1.0, 1.0, 0.0), relaxation=0.5, visible=True,
           anchored=False):
    t = {"label": label, "name": name, "color": [round(x, 3) for x in color],
            "compression": c, "stretch": s, "shear": h,
            "elastic_compression": elastic[0], "elastic_stretch": elastic[1],
            "elastic_shear": elastic[2], "relaxation": relaxation}
    if not visible:
        t["visible"] = False  # deforms with the object, not drawn in 3D
    if anchored:
        t["anchored"] = True  # every element pinned: bone attached to the body
    return t


def write(name, tissues):
    with open(os.path.join(HERE, name), "w") as out:
        json.dump({"tissues": tissues}, out, indent=1)
        out.write("\n")


# CT preset labels (vtkChainMailScanSegmentation / chainmail segment --ct-preset).
write("ct.json", [
    tissue(1, "fat", (1.0, 0.9, 0.5), 0.75, 1.3, 0.15, (0.95, 1.05, 0.03), 0.3),
    tissue(2, "soft tissue", (0.9, 0.6, 0.5), 0.85, 1.15, 0.08, (0.98, 1.02, 0.01), 0.5),
    tissue(3, "bone", (0.95, 0.95, 0.9), 1.0, 1.0, 0.0, (1.0, 1.0, 0.0), 0.0, anchored=True),
])

# insighttoolkit5-examples' k-means segmentation of the T1 head (labels by mean T1 intensity
# and by lying inside the skull-stripped brain or not). Nothing anchored: label 2 is not only the
# skull but also the head's outer layer (Data/README.md, "Anchored tissues").
write("mr_head_kmeans.json", [
    tissue(1, "air around the head", (0.1, 0.1, 0.1), 0.3, 3.0, 1.0, (0.3, 3.0, 1.0), 0.0,
           visible=False),
    tissue(2, "skull, dark scalp", (0.95, 0.95, 0.85), 0.98, 1.02, 0.01, (1.0, 1.0, 0.0), 0.0),
    tissue(3, "scalp fat, skin", (1.0, 0.85, 0.6), 0.8, 1.25, 0.15, (0.95, 1.05, 0.03), 0.4),
    tissue(4, "cerebrospinal fluid", (0.5, 0.7, 1.0), 0.7, 1.3, 0.2, (0.9, 1.1, 0.1), 0.2),
    tissue(5, "grey matter", (0.75, 0.55, 0.55), 0.9, 1.1, 0.06, (1.0, 1.0, 0.0), 0.6),
    tissue(6, "white matter", (0.95, 0.9, 0.85), 0.92, 1.08, 0.05, (1.0, 1.0, 0.0), 0.6),
])

# mricron-data's AAL atlas on the Colin27 brain: every region is brain tissue; deep grey nuclei
# are a little stiffer than cortex, the cerebellum a little softer.
names = sys.argv[1] if len(sys.argv) > 1 else "/usr/share/mricron/templates/aal.nii.txt"
regions = []
with open(names) as f:
    for line in f:
        parts = line.split()
        if len(parts) >= 2 and parts[0].isdigit():
            regions.append((int(parts[0]), parts[1]))
tissues = []
for n, (label, name) in enumerate(regions):
    color = colorsys.hsv_to_rgb((n * 0.61803398875) % 1.0, 0.45, 0.9)
    deep = any(k in name for k in ("Caudate", "Putamen", "Pallidum", "Thalamus"))
    cerebellum = "Cerebelum" in name or "Vermis" in name
    if deep:
        tissues.append(tissue(label, name, color, 0.92, 1.08, 0.05, relaxation=0.6))
    elif cerebellum:
        tissues.append(tissue(label, name, color, 0.88, 1.12, 0.07, relaxation=0.6))
    else:
        tissues.append(tissue(label, name, color, 0.9, 1.1, 0.06, relaxation=0.6))
write("aal_brain.json", tissues)
