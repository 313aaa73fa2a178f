"""The composition: the pipeline from request to mission, the REST API and the CLI."""
