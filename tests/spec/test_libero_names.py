"""Our static copies of LIBERO's names and thresholds match the installed LIBERO."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from leacl.libero_setup import prepare_libero
from leacl.spec.libero_names import OBJECT_CATEGORIES, PROBLEM_CLASSES
from leacl.spec.vocabulary import ARTICULATIONS, VIRTUAL_SITES


@pytest.fixture(scope="module")
def libero_objects():
    prepare_libero()
    from libero.libero.envs.objects import get_object_dict

    return get_object_dict()


def test_object_categories_match_registry(libero_objects):
    assert tuple(sorted(libero_objects)) == OBJECT_CATEGORIES


def test_problem_classes_match_registry():
    prepare_libero()
    import libero.libero.envs.problems  # noqa: F401  (registers the classes)
    from libero.libero.envs.bddl_base_domain import TASK_MAPPING

    assert tuple(sorted(TASK_MAPPING)) == PROBLEM_CLASSES


def test_articulation_thresholds_match_libero(libero_objects):
    for category, art in ARTICULATIONS.items():
        obj = libero_objects[category](name=f"{category}_1")
        props = obj.object_properties["articulation"]
        if art.mode == "open_close":
            active, rest = props["default_open_ranges"], props["default_close_ranges"]
        else:
            active, rest = props["default_turnon_ranges"], props["default_turnoff_ranges"]
        assert tuple(active) == art.active_range and tuple(rest) == art.rest_range, category


def test_every_articulated_libero_category_is_listed(libero_objects):
    from libero.libero.envs.objects.articulated_objects import ArticulatedObject

    for category, cls in libero_objects.items():
        if not issubclass(cls, ArticulatedObject):
            continue
        props = cls(name=f"{category}_1").object_properties["articulation"]
        has_ranges = props.get("default_open_ranges") or props.get("default_turnon_ranges")
        assert bool(has_ranges) == (category in ARTICULATIONS), category


def test_virtual_site_bodies_exist_in_the_assets(libero_objects):
    for site in VIRTUAL_SITES:
        obj = libero_objects[site.category](name=f"{site.category}_1")
        tree = ET.parse(Path(obj.file))
        bodies = {b.get("name") for b in tree.iter("body")}
        # robosuite names an object's root XML body `object` `<name>_main` in the built model.
        xml_body = "object" if site.body == "main" else site.body
        assert xml_body in bodies, (site.category, site.body)


def test_a_config_left_by_another_environment_is_rewritten(tmp_path, monkeypatch):
    import yaml

    from leacl.libero_setup import libero_package_root

    monkeypatch.setenv("LIBERO_CONFIG_PATH", str(tmp_path))
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(
        {"benchmark_root": "/old/venv/libero", "bddl_files": "/old/venv/libero/bddl_files",
         "init_states": "/old/venv/libero/init_files"}))
    prepare_libero()
    written = yaml.safe_load((tmp_path / "config.yaml").read_text())
    assert written["benchmark_root"] == str(libero_package_root())
    before = (tmp_path / "config.yaml").stat().st_mtime_ns
    prepare_libero()  # already right: left alone
    assert (tmp_path / "config.yaml").stat().st_mtime_ns == before
