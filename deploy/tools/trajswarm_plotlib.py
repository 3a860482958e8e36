"""The plot tools' shared code under its earlier flat name: importing trajswarm_plotlib gives the
trajswarm_plot package itself (deploy/tools/trajswarm_plot/), the same module object, so that
code written against the old name sees (and may patch) exactly what the tools use."""

import sys

import trajswarm_plot

sys.modules[__name__] = trajswarm_plot
