"""The generated headings and labels of both deliverables, in the languages offices write in.

:func:`headings` gives, for a BCP 47 tag ("fr", "de-CH"), the words of its primary language, English for a
language not listed here (an office writing in another language still gets its own chapters in it; only
these headings fall back). The keys are the report's parts (``[report] parts``) and the labels every
builder needs around the chapters' figures, tours and annotation links.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["HEADINGS", "LANGUAGES", "headings", "primary_language"]

_KEYS = ("chapters", "model", "segments", "annotations", "views", "tours", "drawings", "deviation", "provenance",
         "rights", "help", "report", "contents", "figure", "annotation", "tour", "step", "previous", "next",
         "open_view", "footnotes", "figure_ref", "close", "back", "end_tour", "start", "paradata", "acquisition",
         "steps", "deviation_figures", "evidence", "decisions", "software", "settings", "result")

HEADINGS: Mapping[str, Mapping[str, str]] = {
    "en": {"chapters": "Report", "model": "The 3D model", "segments": "Segments", "annotations": "Annotations",
           "views": "Views", "tours": "Tours", "drawings": "Sections and elevations",
           "deviation": "Levels of detail and deviation", "provenance": "Acquisition and processing",
           "rights": "Rights and reuse", "help": "Viewing the 3D model", "report": "Report",
           "contents": "Contents", "figure": "Figure", "annotation": "annotation", "tour": "Tour", "step": "Step",
           "previous": "Previous", "next": "Next", "open_view": "Show this view in the 3D model",
           "footnotes": "Notes", "figure_ref": "figure", "close": "Close", "back": "Back to the text",
           "end_tour": "End the tour", "start": "Start",
           "paradata": "Processing and evidence", "acquisition": "Acquisition", "steps": "Processing steps",
           "deviation_figures": "Deviation", "evidence": "Evidence per segment", "decisions": "Who decided what",
           "software": "Software", "settings": "Settings", "result": "Result"},
    "fr": {"chapters": "Rapport", "model": "Le modèle 3D", "segments": "Parties", "annotations": "Annotations",
           "views": "Vues", "tours": "Visites guidées", "drawings": "Coupes et élévations",
           "deviation": "Niveaux de détail et écarts", "provenance": "Acquisition et traitement",
           "rights": "Droits et réutilisation", "help": "Consulter le modèle 3D", "report": "Rapport",
           "contents": "Sommaire", "figure": "Figure", "annotation": "annotation", "tour": "Visite",
           "step": "Étape", "previous": "Précédent", "next": "Suivant",
           "open_view": "Afficher cette vue dans le modèle 3D", "footnotes": "Notes",
           "figure_ref": "figure", "close": "Fermer", "back": "Retour au texte", "end_tour": "Terminer la visite",
           "start": "Commencer",
           "paradata": "Traitement et sources", "acquisition": "Acquisition", "steps": "Étapes du traitement",
           "deviation_figures": "Écarts", "evidence": "Sources de chaque partie",
           "decisions": "Qui a décidé quoi", "software": "Logiciel", "settings": "Paramètres",
           "result": "Résultat"},
    "it": {"chapters": "Relazione", "model": "Il modello 3D", "segments": "Parti", "annotations": "Annotazioni",
           "views": "Viste", "tours": "Percorsi guidati", "drawings": "Sezioni e prospetti",
           "deviation": "Livelli di dettaglio e scostamenti", "provenance": "Acquisizione ed elaborazione",
           "rights": "Diritti e riuso", "help": "Consultare il modello 3D", "report": "Relazione",
           "contents": "Indice", "figure": "Figura", "annotation": "annotazione", "tour": "Percorso",
           "step": "Tappa", "previous": "Precedente", "next": "Successivo",
           "open_view": "Mostra questa vista nel modello 3D", "footnotes": "Note",
           "figure_ref": "figura", "close": "Chiudi", "back": "Torna al testo", "end_tour": "Termina il percorso",
           "start": "Inizia",
           "paradata": "Elaborazione e fonti", "acquisition": "Acquisizione", "steps": "Fasi dell'elaborazione",
           "deviation_figures": "Scostamenti", "evidence": "Fonti di ogni parte",
           "decisions": "Chi ha deciso cosa", "software": "Software", "settings": "Impostazioni",
           "result": "Risultato"},
    "de": {"chapters": "Bericht", "model": "Das 3D-Modell", "segments": "Bauteile", "annotations": "Anmerkungen",
           "views": "Ansichten", "tours": "Rundgänge", "drawings": "Schnitte und Ansichten",
           "deviation": "Detailstufen und Abweichungen", "provenance": "Erfassung und Verarbeitung",
           "rights": "Rechte und Nachnutzung", "help": "Das 3D-Modell ansehen", "report": "Bericht",
           "contents": "Inhalt", "figure": "Abbildung", "annotation": "Anmerkung", "tour": "Rundgang",
           "step": "Schritt", "previous": "Zurück", "next": "Weiter",
           "open_view": "Diese Ansicht im 3D-Modell zeigen", "footnotes": "Anmerkungen",
           "figure_ref": "Abbildung", "close": "Schließen", "back": "Zurück zum Text", "end_tour": "Rundgang beenden",
           "start": "Starten",
           "paradata": "Verarbeitung und Befund", "acquisition": "Erfassung", "steps": "Verarbeitungsschritte",
           "deviation_figures": "Abweichungen", "evidence": "Befund je Bauteil",
           "decisions": "Wer was entschieden hat", "software": "Software", "settings": "Einstellungen",
           "result": "Ergebnis"},
    "es": {"chapters": "Informe", "model": "El modelo 3D", "segments": "Partes", "annotations": "Anotaciones",
           "views": "Vistas", "tours": "Recorridos guiados", "drawings": "Secciones y alzados",
           "deviation": "Niveles de detalle y desviación", "provenance": "Adquisición y procesamiento",
           "rights": "Derechos y reutilización", "help": "Consultar el modelo 3D", "report": "Informe",
           "contents": "Índice", "figure": "Figura", "annotation": "anotación", "tour": "Recorrido",
           "step": "Paso", "previous": "Anterior", "next": "Siguiente",
           "open_view": "Mostrar esta vista en el modelo 3D", "footnotes": "Notas",
           "figure_ref": "figura", "close": "Cerrar", "back": "Volver al texto", "end_tour": "Terminar el recorrido",
           "start": "Empezar",
           "paradata": "Procesamiento y evidencias", "acquisition": "Adquisición",
           "steps": "Pasos del procesamiento", "deviation_figures": "Desviación",
           "evidence": "Evidencia de cada parte", "decisions": "Quién decidió qué", "software": "Software",
           "settings": "Parámetros", "result": "Resultado"},
}
"""Primary language -> key -> words. Every language has every key of :data:`_KEYS`."""

LANGUAGES = tuple(HEADINGS)


def primary_language(tag: str) -> str:
    """The primary language subtag of a BCP 47 tag: "de-CH" -> "de"."""
    return tag.split("-", 1)[0].lower()


def headings(tag: str) -> Mapping[str, str]:
    """The headings and labels for the language ``tag`` (English when it is not one of :data:`LANGUAGES`)."""
    return HEADINGS.get(primary_language(tag), HEADINGS["en"])
