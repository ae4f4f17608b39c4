"""Check a sweep folder DIR against the layout signac (>= 2.0) reads, with json only
(signac is not in Debian): DIR/.signac/config; per run DIR/workspace/<id>/ with
signac_statepoint.json whose signac job id (MD5 of json.dumps(sp, sort_keys=True))
is <id>, and signac_job_document.json holding every scalar of the run's summary.json.
Exit 0 if all hold, else 1 naming the first that does not. Called by
tests/unit/test_formats.c."""
import hashlib
import json
import os
import sys

d = sys.argv[1]


def check(cond, what):
    if not cond:
        print("sweep (signac layout): " + what)
        sys.exit(1)


check(os.path.isfile(os.path.join(d, ".signac", "config")), "no .signac/config")
ws = os.path.join(d, "workspace")
jobs = sorted(os.listdir(ws))
check(len(jobs) > 0, "no runs in the workspace")
for job in jobs:
    folder = os.path.join(ws, job)
    sp = json.load(open(os.path.join(folder, "signac_statepoint.json")))
    check(hashlib.md5(json.dumps(sp, sort_keys=True).encode()).hexdigest() == job,
          "%s: the statepoint's signac id differs from the folder name" % job)
    summary = json.load(open(os.path.join(folder, "summary.json")))
    doc = json.load(open(os.path.join(folder, "signac_job_document.json")))
    scalars = {k: v for k, v in summary.items() if isinstance(v, (int, float, str, bool)) or v is None}
    check(len(scalars) > 10, "%s: summary.json has only %d scalars" % (job, len(scalars)))
    for k, v in scalars.items():
        check(k in doc, "%s: %s missing from signac_job_document.json" % (job, k))
        check(doc[k] == v and type(doc[k]) is type(v), "%s: %s is %r in the job document, %r in summary.json" % (job, k, doc[k], v))
    extra = set(doc) - set(scalars)
    check(not extra, "%s: the job document has keys summary.json has not as scalars: %s" % (job, sorted(extra)))
    check(doc["seed"] == sp["seed"], "%s: the document's seed differs from the statepoint's" % job)
print("sweep: %d runs in signac's layout, job documents equal to their summaries' scalars" % len(jobs))
