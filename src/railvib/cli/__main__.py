import sys

from railvib.cli.main import main

sys.exit(main())
