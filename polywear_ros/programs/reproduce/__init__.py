"""``polywear reproduce``: the seed's tables and figures against ours, on one HTML page."""
