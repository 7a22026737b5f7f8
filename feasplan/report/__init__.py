"""What a person reads: the JSON documents and summary rows, the table, the PNG plots and the
HTML report (matplotlib and plotly are imported only by their modules)."""
