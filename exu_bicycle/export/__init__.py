"""Result files: CSV tables (:mod:`.tables`) and the ADAMS PostProcessor spreadsheet layout,
each written atomically (a failed write never leaves half a file).
"""
