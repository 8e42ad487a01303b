"""The vehicle at speed: track inputs with wheelset delays, random and time-domain response, ride indices."""
