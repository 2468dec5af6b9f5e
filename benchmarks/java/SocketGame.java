// One headless game on the reference Java microRTS where a player may be microRTS's SocketAI client.
//
// Usage: java -cp <classes>:<microRTS jars> SocketGame --map PATH --ai0 SPEC --ai1 SPEC
//            [--max-cycles N] [--utt 2] [--conflict 1] [--trace PATH] [--pre-game MS] [--budget MS]
//
// SPEC is an AI class (built as every harness builds it, Harness.build) or socket:HOST:PORT[:json|xml], which is
// new SocketAI(budget, -1, HOST, PORT, language, utt): microRTS's client of the socket protocol.
// The loop is GameRunner's (microRTS's): reset() both AIs, optionally preGameAnalysis(gs, MS), then
// each cycle getAction for both on the same state, issueSafe player 0's then player 1's, cycle();
// at the end gameOver(winner) for both, as microRTS's tournaments do. Unit IDs start at 0.
// --trace writes the game in the golden JSON-lines format. One JSON line goes to stdout:
//   {"winner":w,"cycles":c,"ns":t,"decisions":[n0,n1],"decision_ns":[s0,s1],"max_decision_ns":[m0,m1]}
import ai.core.AI;
import ai.socket.SocketAI;
import java.io.FileWriter;
import java.io.PrintWriter;
import java.util.Map;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.units.Unit;
import rts.units.UnitTypeTable;

public class SocketGame {
    static AI build(String spec, UnitTypeTable utt, int budget) throws Exception {
        if (spec.startsWith("socket:")) {
            String[] p = spec.split(":");
            int language = p.length > 3 && p[3].equals("xml") ? SocketAI.LANGUAGE_XML : SocketAI.LANGUAGE_JSON;
            return new SocketAI(budget, -1, p[1], Integer.parseInt(p[2]), language, utt);
        }
        return Harness.build(spec, utt);
    }

    public static void main(String[] args) throws Exception {
        Map<String, String> o = Harness.options(args, "--map", "--ai0", "--ai1", "--max-cycles", "--utt", "--conflict",
                "--trace", "--pre-game", "--budget");
        String map = o.get("--map"), ai0 = o.get("--ai0"), ai1 = o.get("--ai1"), trace = o.get("--trace");
        int maxCycles = Harness.option(o, "--max-cycles", 3000), budget = Harness.option(o, "--budget", 100);
        int version = Harness.option(o, "--utt", 2), conflict = Harness.option(o, "--conflict", 1);
        long preGame = Harness.option(o, "--pre-game", -1);
        UnitTypeTable utt = new UnitTypeTable(version, conflict);
        Unit.next_ID = 0;
        PhysicalGameState pgs = PhysicalGameState.load(map, utt);
        GameState gs = new GameState(pgs, utt);
        AI[] ais = {build(ai0, utt, budget), build(ai1, utt, budget)};
        ais[0].reset();
        ais[1].reset();
        if (preGame >= 0) {
            ais[0].preGameAnalysis(gs, preGame);
            ais[1].preGameAnalysis(gs, preGame);
        }
        PrintWriter tw = trace != null ? new PrintWriter(new FileWriter(trace)) : null;
        if (tw != null) tw.println(GameRunner.state(gs, "init"));
        long[] n = new long[2], sum = new long[2], max = new long[2];
        long t0 = System.nanoTime();
        boolean over;
        do {
            PlayerAction[] pa = new PlayerAction[2];
            for (int p = 0; p < 2; p++) {
                long s = System.nanoTime();
                pa[p] = ais[p].getAction(p, gs);
                long d = System.nanoTime() - s;
                n[p]++;
                sum[p] += d;
                max[p] = Math.max(max[p], d);
            }
            if (tw != null) {
                tw.println(GameRunner.actions(gs.getTime(), 0, pa[0]));
                tw.println(GameRunner.actions(gs.getTime(), 1, pa[1]));
            }
            gs.issueSafe(pa[0]);
            gs.issueSafe(pa[1]);
            over = gs.cycle();
            if (tw != null) tw.println(GameRunner.state(gs, "after_cycle"));
        } while (!over && gs.getTime() < maxCycles);
        long ns = System.nanoTime() - t0;
        if (tw != null) tw.close();
        ais[0].gameOver(gs.winner());
        ais[1].gameOver(gs.winner());
        System.out.println("{\"winner\":" + gs.winner() + ",\"cycles\":" + gs.getTime() + ",\"ns\":" + ns
                + ",\"decisions\":[" + n[0] + "," + n[1] + "],\"decision_ns\":[" + sum[0] + "," + sum[1]
                + "],\"max_decision_ns\":[" + max[0] + "," + max[1] + "]}");
        System.exit(0);
    }
}
