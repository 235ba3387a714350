"""The README and docs/ against the tree: size, links, and the node parameter tables."""
import pathlib
import re

import pytest
import yaml

pytestmark = pytest.mark.compute

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
NODES = {  # package -> its node module
    "pitch_model": "pitch_model/node/model_node.py",
    "pitch_optimizer": "pitch_optimizer/node/optimizer_node.py",
    "pitch_analysis": "pitch_analysis/node/analysis_node.py",
}


def documents():
    return [README, *sorted((ROOT / "docs").glob("*.md"))]


def test_readme_stays_under_15_kb_and_names_the_ci_command():
    assert README.stat().st_size < 15000
    ci_lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert "./scripts/test" in ci_lines
    assert re.search(r"^\./scripts/test$", README.read_text(), re.MULTILINE)


@pytest.mark.parametrize("document", documents(), ids=lambda p: p.name)
def test_relative_links_point_at_files_of_the_tree(document):
    text = document.read_text()
    links = [m for m in re.findall(r"\]\(([^)\s]+)\)", text) if not re.match(r"[a-z]+:", m)]
    missing = [link for link in links if not (document.parent / link.split("#")[0]).exists()]
    assert missing == []


def readme_table(package: str) -> set[str]:
    """First-column names of the README's parameter table of ``package``."""
    text = README.read_text()
    start = text.index(f"`{package}` (`config/{package}.yaml`)")
    rows = []
    for line in text[start:].splitlines()[1:]:
        if rows and not line.startswith("|"):
            break
        if line.startswith("|"):
            rows.append(line)
    return {m.group(1) for row in rows[2:] if (m := re.match(r"\| `(\w+)` \|", row))}


@pytest.mark.parametrize("package", sorted(NODES))
def test_every_declared_parameter_is_in_the_readme_table_and_the_config_yaml(package):
    source = (ROOT / "ros_ws" / "src" / package / NODES[package]).read_text()
    declared = set(re.findall(r"declare_parameter\(\s*\"(\w+)\"", source))
    config = yaml.safe_load((ROOT / "ros_ws" / "src" / package / "config" / f"{package}.yaml").read_text())
    assert declared
    assert readme_table(package) == declared
    assert set(config[package]["ros__parameters"]) == declared
