#include "viewer/chart.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "viewer/display.h"

namespace radsim {

std::string write_loglog_chart(const std::string& png_path, const ChartSpec& spec) {
    const XConnection x;  // outlives the view and its window
    if (!x.problem().empty()) return x.problem() + ": run under xvfb-run -a to get the PNG charts";

    vtkNew<vtkContextView> view;
    view->GetRenderWindow()->SetDisplayId(x.display());
    view->GetRenderer()->SetBackground(1, 1, 1);
    view->GetRenderWindow()->SetSize(spec.width, spec.height);
    view->GetRenderWindow()->SetOffScreenRendering(1);
    vtkNew<vtkChartXY> chart;
    view->GetScene()->AddItem(chart);
    chart->SetTitle(spec.title);
    chart->GetTitleProperties()->SetFontSize(18);
    chart->SetShowLegend(true);
    chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::RIGHT);
    chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);

    // Distinct colours (Okabe–Ito, readable by colour-blind people).
    const unsigned char colours[][3] = {{0, 114, 178},   {213, 94, 0},  {0, 158, 115},
                                        {204, 121, 167}, {230, 159, 0}, {86, 180, 233},
                                        {0, 0, 0}};
    int k = 0;
    double xlo = HUGE_VAL, xhi = 0, ylo = HUGE_VAL, yhi = 0;
    for (const ChartSeries& s : spec.series) {
        vtkNew<vtkTable> table;
        vtkNew<vtkDoubleArray> xs, ys;
        xs->SetName((spec.x_label + "##" + s.name).c_str());
        ys->SetName(s.name.c_str());
        table->AddColumn(xs);
        table->AddColumn(ys);
        std::vector<std::pair<double, double>> pts;
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
            if (s.x[i] > 0 && s.y[i] > 0) pts.emplace_back(s.x[i], s.y[i]);
        if (pts.empty()) continue;
        for (auto& [x, y] : pts) {
            xlo = std::min(xlo, x), xhi = std::max(xhi, x);
            ylo = std::min(ylo, y), yhi = std::max(yhi, y);
        }
        table->SetNumberOfRows(vtkIdType(pts.size()));
        for (size_t i = 0; i < pts.size(); ++i) {
            table->SetValue(vtkIdType(i), 0, pts[i].first);
            table->SetValue(vtkIdType(i), 1, pts[i].second);
        }
        vtkPlot* line = chart->AddPlot(s.markers_only ? vtkChart::POINTS : vtkChart::LINE);
        line->SetInputData(table, 0, 1);
        const unsigned char* c = colours[k++ % 7];
        line->SetColor(c[0], c[1], c[2], 255);
        line->SetWidth(2.0);
        if (auto* p = vtkPlotPoints::SafeDownCast(line)) p->SetMarkerStyle(vtkPlotPoints::CIRCLE);
    }
    for (int a : {vtkAxis::BOTTOM, vtkAxis::LEFT}) {
        vtkAxis* axis = chart->GetAxis(a);
        axis->SetLogScale(true);
        // Every point inside, with head room above for the legend.
        if (xhi > 0) {
            axis->SetBehavior(vtkAxis::FIXED);
            if (a == vtkAxis::BOTTOM)
                axis->SetUnscaledRange(xlo / 1.5, xhi * 1.5);
            else
                axis->SetUnscaledRange(ylo / 1.5, yhi * 4.0);
        }
        axis->SetTitle(a == vtkAxis::BOTTOM ? spec.x_label : spec.y_label);
        axis->GetTitleProperties()->SetFontSize(14);
        axis->GetLabelProperties()->SetFontSize(12);
    }
    view->GetRenderWindow()->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(view->GetRenderWindow());
    grab->ReadFrontBufferOff();
    grab->Update();
    vtkNew<vtkPNGWriter> png;
    png->SetFileName(png_path.c_str());
    png->SetInputConnection(grab->GetOutputPort());
    png->Write();
    if (png->GetErrorCode() != 0) return png_path + ": cannot write";
    return "";
}

}  // namespace radsim
