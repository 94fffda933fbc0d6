"""Figures: the library's own (PNG, SVG), the same bytes as `run --plots`, `compare --plots` and
`silentrun plot`; valid PNGs; refusals."""

import struct
import zlib

import pytest

import silentrun as sr
from conftest import RANDOM, SMALL, folder_bytes, run_cli

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_size(data: bytes) -> "tuple[int, int]":
    """(width, height) of a PNG, after checking every chunk's CRC, the 8-bit RGB header and that
    the image data inflates to exactly height rows of 1 + 3·width bytes."""
    assert data[:8] == PNG_MAGIC
    pos, chunks = 8, []
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length : pos + 12 + length])
        assert zlib.crc32(kind + body) == crc, kind
        chunks.append((kind, body))
        pos += 12 + length
    assert pos == len(data) and chunks[0][0] == b"IHDR" and chunks[-1] == (b"IEND", b"")
    width, height, depth, colour = struct.unpack(">IIBB", chunks[0][1][:10])
    assert (depth, colour) == (8, 2)  # 8-bit RGB
    pixels = zlib.decompress(b"".join(body for kind, body in chunks if kind == b"IDAT"))
    assert len(pixels) == height * (1 + 3 * width)
    return width, height


def check_figures(figures: dict, width: int = 1200) -> None:
    """Every PNG valid, `width` wide, of a sensible height and size; every SVG an SVG document."""
    assert figures
    for name, data in figures.items():
        if name.endswith(".png"):
            w, h = png_size(data)
            assert w == width and width // 4 <= h <= 2 * width, (name, w, h)
            assert 5_000 < len(data) < 5_000_000, (name, len(data))
        else:
            assert name.endswith(".svg")
            text = data.decode("utf-8")
            assert text.lstrip().startswith("<svg") and text.rstrip().endswith("</svg>"), name
            assert f'width="{width}"' in text[:300], name


@pytest.mark.parametrize(
    "scenario, args",
    [
        (SMALL, {}),
        (RANDOM, {"vehicle": "remus100", "seed": 3}),  # with the actuator time series
        (None, {"seed": 2}),  # the built-in default: real currents (grid)
    ],
)
def test_run_plots_are_the_command_lines(cli, tmp_path, scenario, args):
    flags = []
    for k, v in args.items():
        flags += [f"--{k.replace('_', '-')}", str(v)]
    given = [] if scenario is None else [str(scenario)]
    run_cli(cli, "run", *given, *flags, "--plots", "--out", str(tmp_path / "cli"))
    expected = folder_bytes(tmp_path / "cli")
    r = sr.run(None if scenario is None else str(scenario), out=tmp_path / "py", plots=True, **args)
    assert folder_bytes(tmp_path / "py") == expected
    if scenario is not None:
        r.write(tmp_path / "again", plots=True)
        assert folder_bytes(tmp_path / "again") == expected
    # In memory: the same figures, in the library's order.
    figures = r.figures()
    assert {f"figures/{n}": b for n, b in figures.items()} == {
        k: v for k, v in expected.items() if k.startswith("figures/")
    }
    names = list(figures)  # kind by kind, each in PNG then SVG
    assert names[0].startswith("currents_t") and names[0].endswith(".png") and names[1] == names[0][:-3] + "svg"
    assert ("timeseries_actuators.png" in figures) == (args.get("vehicle") == "remus100")
    check_figures(figures)


def test_figures_with_options_are_the_plot_commands(cli, tmp_path):
    run_cli(cli, "run", str(RANDOM), "--seed", "5", "--out", str(tmp_path / "cli"))
    run_cli(cli, "plot", str(tmp_path / "cli"), "--kind", "paths,energy,potential", "--times", "0.25h,1260",
            "--vehicle", "1", "--format", "png", "--width", "800")
    expected = folder_bytes(tmp_path / "cli" / "figures")
    assert sorted(expected) == sorted(
        ["paths.png", "energy_t0.25h.png", "energy_t0.35h.png", "potential_v1_t0.25h.png", "potential_v1_t0.35h.png"]
    )
    r = sr.run(str(RANDOM), seed=5)
    options = dict(kinds=["paths", "energy", "potential"], times=["0.25h", 1260.0], vehicle=1, formats="png",
                   width_px=800)
    figures = r.figures(tmp_path / "py", **options)
    assert folder_bytes(tmp_path / "py") == expected == figures
    check_figures(figures, width=800)
    # Drawn from the folder alone, as `silentrun plot` draws: the same bytes.
    assert sr.load_run(tmp_path / "cli").figures(**options) == expected
    # Times as the flag's text, kinds as a comma-separated text.
    assert r.figures(kinds="paths, energy", times="15min,21min", formats=["png"], width_px=800, vehicle=1) == {
        k: v for k, v in expected.items() if not k.startswith("potential")
    }


def test_compare_plots_are_the_command_lines(cli, tmp_path):
    args = ["--runs", "2", "--seed", "4", "--strategies", "potential-field,minimum-energy"]
    run_cli(cli, "compare", str(SMALL), *args, "--plots", "--out", str(tmp_path / "cli"))
    expected = folder_bytes(tmp_path / "cli")
    assert {"figures/compare.png", "figures/compare.svg", "runs/minimum-energy/figures/paths.png"} <= set(expected)
    c = sr.compare(str(SMALL), runs=2, seed=4, strategies=["potential-field", "minimum-energy"],
                   out=tmp_path / "py", plots=True)
    assert folder_bytes(tmp_path / "py") == expected
    c.write(tmp_path / "again", plots=True)
    assert folder_bytes(tmp_path / "again") == expected
    figures = c.figures(tmp_path / "figs")
    assert list(figures) == ["compare.png", "compare.svg"]
    assert figures["compare.png"] == expected["figures/compare.png"]
    assert figures["compare.svg"] == expected["figures/compare.svg"]
    assert folder_bytes(tmp_path / "figs") == figures
    check_figures(figures)
    # `silentrun plot COMPARE --format png --width 900` redraws it from the folder alone.
    run_cli(cli, "plot", str(tmp_path / "cli"), "--format", "png", "--width", "900")
    narrow = c.figures(formats="png", width_px=900)
    assert narrow == {"compare.png": (tmp_path / "cli" / "figures" / "compare.png").read_bytes()}
    check_figures(narrow, width=900)


def test_the_compare_figure_with_the_optimal_bound(cli, tmp_path):
    """The compare figure with `--optimal` (its bound marked), from a compare without a folder;
    written afterwards with `plots`, the folder of `compare --optimal --plots`."""
    args = ["--runs", "1", "--strategies", "guided,minimum-energy", "--optimal"]
    run_cli(cli, "compare", str(SMALL), *args, "--plots", "--out", str(tmp_path / "cli"))
    c = sr.compare(str(SMALL), runs=1, strategies=["guided", "minimum-energy"], optimal=True)
    assert c.figures()["compare.png"] == (tmp_path / "cli" / "figures" / "compare.png").read_bytes()
    c.write(tmp_path / "py", plots=True)
    assert folder_bytes(tmp_path / "py") == folder_bytes(tmp_path / "cli")


def test_figures_refuse_bad_options_and_files_in_the_way(tmp_path):
    r = sr.run(SMALL)
    with pytest.raises(sr.SilentrunError, match="kinds: unknown figure kind `heat`"):
        r.figures(kinds="heat")
    with pytest.raises(sr.SilentrunError, match="formats: unknown image format `jpg`"):
        r.figures(formats="jpg")
    with pytest.raises(sr.SilentrunError, match="times: time `soon`"):
        r.figures(times=["soon"])
    with pytest.raises(sr.SilentrunError, match="width_px 100: use 400 to 6000 px"):
        r.figures(width_px=100)
    with pytest.raises(sr.SilentrunError, match="no vehicle 7: the run has vehicles 0 to 1"):
        r.figures(kinds="potential", vehicle=7)
    with pytest.raises(sr.SilentrunError, match="give out"):
        sr.run(SMALL, plots=True)
    with pytest.raises(sr.SilentrunError, match="give out"):
        sr.compare(SMALL, runs=1, plots=True)
    # A compare's figure is not a run's.
    assert r.figures(kinds="compare") == {}
    # Files of the same names are refused (nothing written), overwritten with force; others are kept.
    out = tmp_path / "figs"
    out.mkdir()
    (out / "paths.png").write_bytes(b"old")
    (out / "notes.txt").write_text("mine")
    with pytest.raises(sr.SilentrunError, match=r"paths\.png already there; give force=True"):
        r.figures(out, kinds="paths,timeseries", formats="png")
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "paths.png"]
    figures = r.figures(out, kinds="paths,timeseries", formats="png", force=True)
    assert (out / "paths.png").read_bytes() == figures["paths.png"] != b"old"
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "paths.png", "timeseries_energy.png"]
    c = sr.compare(SMALL, runs=1, strategies="minimum-energy")
    (out / "compare.svg").write_text("<svg/>")
    with pytest.raises(sr.SilentrunError, match=r"compare\.svg already there"):
        c.figures(out)
    assert not (out / "compare.png").exists()
