"""The study: multibody against theory for a scenario (:mod:`.compare`), the runs that say why
they part (:mod:`.reconciliation`), the report that puts it together (:mod:`.report`) and the
FMVSS 126 sine-with-dwell procedure (:mod:`.fmvss126`).
"""
