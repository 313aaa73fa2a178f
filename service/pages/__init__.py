"""The plan page and the plan list: self-contained HTML a person reads in a browser.

The markup is in Jinja2 templates (``service/templates/``: ``base.html`` the frame,
``macros.html`` the tables, facts and link lists, ``plan.html`` and ``plans.html`` the two
pages); this package turns a plan document into what they show, as plain text. The templates
autoescape every value, so text from a user (objective names, the plan id, anything in the
documents) is shown as typed and never read as markup; nothing here builds HTML.

Self-contained means the page needs nothing from outside the service: no scripts at all, no
web fonts (the system's own sans-serif), no stylesheet to fetch, not even a favicon request. The
stylesheet is a static file, ``service/static/plan.css``, whose text each page carries in its
``<style>`` element, so a saved page looks as it did; the app serves the same file at
``/static/plan.css`` for anything else that wants it. The figures are ``<img>`` elements
pointing at the figure routes of the same plan, so the HTML stays small and the browser fetches,
decodes and caches each figure on its own. Every link is relative to the page
(``figures/grid.svg`` from ``/plans/{id}/view``), so the page also works behind a proxy that
serves the API under a path prefix.

Layout: one column up to a laptop's width, figures side by side when there is room for two,
tables that scroll sideways inside their own box on a narrow screen instead of widening the page.

One job per module: :mod:`.templates` renders a template with the stylesheet, :mod:`.text`
writes numbers and times as a person reads them, :mod:`.shapes` holds the links, cells and
tables the templates take apart, :mod:`.zones` says what the zones, rally points and vehicle
check came to, :mod:`.plan` and :mod:`.plan_list` fill the two pages.
"""
