"""The browser GUI (``aeroswarm gui``) and the replay viewer (``aeroswarm replay``), on viser."""
