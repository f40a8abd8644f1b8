"""The fuzz suite of hostile and broken inputs (issue 11): cases.py builds them, runner.py runs them."""
