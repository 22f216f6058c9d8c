"""The pieces of ``tether bench core``: one module per figure, plus the shared helpers and the report."""
