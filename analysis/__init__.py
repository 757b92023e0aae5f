"""Analysis of the results store: load -> curves -> statistics -> figures -> report.

Reads only the tidy Parquet results and their manifests; it never imports agents or worlds.

- :mod:`analysis.load`: directories, files, globs -> one checked frame (:class:`ResultsError`)
- :mod:`analysis.curves`: best-so-far quantiles and success rates per episode over runs
- :mod:`analysis.keynumbers`: the paper's key numbers, paper vs ours
- :mod:`analysis.stats`: bootstrap CI, Mann-Whitney U, A12, Holm, Wilson (numpy in, numpy out)
- :mod:`analysis.tables`: those statistics at checkpoint episodes; run health
- :mod:`analysis.figures`: Figure 2 and the success-rate figure (PNG + SVG)
- :mod:`analysis.report`, :mod:`analysis.cli`: ``nfac-report DIR... [-o OUT]``
"""

from analysis.load import ResultsError, ResultsStore, load_results, load_store

__all__ = ["ResultsError", "ResultsStore", "load_results", "load_store"]
