"""Analysis of the results store: load -> curves -> statistics -> figures -> report.

Reads only the tidy Parquet results and their manifests; it never imports agents or worlds.
Start at :func:`load_results` (a campaign as one pandas frame; its docstring lists the columns).

- :mod:`analysis.load`: directories, files, globs -> one checked frame (:class:`ResultsError`)
- :mod:`analysis.spec`: the world and agent facts the analysis needs (its own copy)
- :mod:`analysis.curves`: best-so-far quantiles and success rates per episode over runs
- :mod:`analysis.keynumbers`: the paper's key numbers, paper vs ours
- :mod:`analysis.stats`: bootstrap CI, Mann-Whitney U, A12, Holm, Wilson (numpy in, numpy out)
- :mod:`analysis.tables`: those statistics at checkpoint episodes; run health
- :mod:`analysis.figures`: Figure 2 and the success-rate figure (PNG + SVG)
- :mod:`analysis.defaults`: the settings a run's manifest changed from conf/, and from where
- :mod:`analysis.sections`: what the report says, section by section
- :mod:`analysis.document`: the report's blocks and their HTML and Markdown renderings
- :mod:`analysis.formatting`: numbers, integer runs, JSON and paths as the report shows them
- :mod:`analysis.report`: compute everything and write the report directory
- :mod:`analysis.cli`: ``nfac-report DIR... [-o OUT]``
"""

from analysis.load import ResultsError, ResultsStore, load_results, load_store

__all__ = ["ResultsError", "ResultsStore", "load_results", "load_store"]
