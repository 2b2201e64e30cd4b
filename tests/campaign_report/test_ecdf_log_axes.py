"""Issue 22 item 12: the ECDF figure's log-scale panels had no usable x labels (a linear
MaxNLocator set after set_xscale("log") put the ticks where the log formatter writes none).
Draws the figure of a campaign whose metrics span 1, 3 and 5 decades and one linear metric,
and checks that every panel has at least two labelled x ticks inside its view.

    test_ecdf_log_axes.py PYTHON_DIR
"""
import sys
import types

import numpy as np


def labelled_ticks(ax):
    low, high = sorted(ax.get_xlim())
    labels = []
    for tick in ax.xaxis.get_major_ticks():
        value = tick.get_loc()
        text = tick.label1.get_text().strip()
        if low <= value <= high and tick.label1.get_visible() and text:
            labels.append(text)
    return labels


def main(python_dir):
    sys.path.insert(0, python_dir)
    import campaign_report as report
    report.load_matplotlib()
    report.style()
    rng = np.random.default_rng(22)
    n = 300
    spans = {"one_decade_m": (2e-3, 2.5e-2), "three_decades_m": (1e-4, 1e-1),
             "five_decades_s": (1e-6, 1e-1), "linear_V": (2.0, 9.0)}
    metrics = {name: np.exp(rng.uniform(np.log(a), np.log(b), n)) for name, (a, b) in
               spans.items()}
    campaign = types.SimpleNamespace(
        metric_names=list(spans), metrics=metrics, status=np.array(["completed"] * n),
        controller=np.array(["pid", "abc"] * (n // 2)), controllers=["pid", "abc"],
        meta={"name": "ticks"})
    figures = []
    outputs = types.SimpleNamespace(save_figure=lambda fig, stem: figures.append(fig))
    report.draw_ecdf(campaign, outputs, "ecdf", report.controller_colours(campaign.controllers))
    fig = figures[0]
    fig.canvas.draw()
    failures = []
    scales = {}
    for ax in fig.axes:
        if not ax.get_visible() or not ax.get_title():
            continue
        scales[ax.get_title()] = ax.get_xscale()
        labels = labelled_ticks(ax)
        print(f"{ax.get_title()} ({ax.get_xscale()}): {labels}")
        if len(labels) < 2:
            failures.append(f"{ax.get_title()}: {len(labels)} labelled x ticks {labels}")
    expected = {"one_decade_m": "linear", "three_decades_m": "log", "five_decades_s": "log",
                "linear_V": "linear"}
    if scales != expected:
        failures.append(f"scales {scales}, expected {expected}")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
