"""`python -m strata_post`: see [`strata_post.cli`]."""

import sys

from .cli import main

sys.exit(main())
