"""generated/ is stamped with the hash of the derivation sources and reproducible."""
import json
import subprocess
import sys

from derivation import report
from derivation.stamp import GENERATED, ROOT, source_hash, stamp


def test_manifest_stamp_matches_the_derivation_sources():
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    assert manifest["source_hash"] == source_hash(), "derivation/ changed: run `make derive` and commit"


def test_every_generated_file_carries_the_stamp():
    digest = source_hash()
    for path in GENERATED.iterdir():
        if path.suffix in (".c", ".h", ".md"):
            assert digest in path.read_text().splitlines()[0], path.name


def test_derivation_report_is_reproducible():
    assert report.render(stamp(source_hash())) == (GENERATED / "DERIVATION.md").read_text()


def test_importing_tlpgen_does_not_import_sympy():
    code = "import sys, tlpgen, tlpgen.params; sys.exit(1 if 'sympy' in sys.modules else 0)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0
