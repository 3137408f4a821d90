# The command line (garmentsketch); filled in with the CLI.
