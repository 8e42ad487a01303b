"""The seed paper's studies, each a function that returns data, figures and findings computed from the data.

Each study returns a :class:`~railvib.studies.common.StudyResult`; ``railvib study NAME -o DIR`` writes it.
"""

STUDIES = ("unbalance", "impact", "two-stage", "section4")
