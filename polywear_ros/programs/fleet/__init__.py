"""Fleet history: wheel histories across runs from the condition store, forecasts, reports."""
