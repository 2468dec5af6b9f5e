// microRTS's reference servers of the socket protocol, on a port of our choosing.
//
// Usage: java -cp <classes>:<microRTS jars> SocketServer --port N [--language json|xml] [--ai CLASS]
//
// Runs ai.socket.JSONSocketWrapperAI.runServer (or XMLSocketWrapperAI.runServer) with the AI
// (default ai.abstraction.WorkerRush), built with a UnitTypeTable of version 2 as every harness builds
// AIs (Harness.build); the client's utt message replaces that table. This is what
// `java ai.socket.JSONSocketWrapperAI` does, except for the port (microRTS's main always uses 9898)
// and the table it starts with.
import ai.core.AIWithComputationBudget;
import ai.socket.JSONSocketWrapperAI;
import ai.socket.XMLSocketWrapperAI;
import java.util.Map;
import rts.units.UnitTypeTable;

public class SocketServer {
    public static void main(String[] args) throws Exception {
        Map<String, String> o = Harness.options(args, "--port", "--language", "--ai");
        int port = Harness.option(o, "--port", 9898);
        String language = o.getOrDefault("--language", "json"), ai = o.getOrDefault("--ai", "ai.abstraction.WorkerRush");
        AIWithComputationBudget bot = (AIWithComputationBudget) Harness.build(ai, new UnitTypeTable(2));
        System.out.println("serving " + ai + " in " + language + " on port " + port);
        System.out.flush();
        if (language.equals("xml")) XMLSocketWrapperAI.runServer(bot, port);
        else JSONSocketWrapperAI.runServer(bot, port);
    }
}
